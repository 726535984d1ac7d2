#pragma once
/// `asmc identify` lives in a module of its own, libasmc_identify.so, with
/// Ceres and everything Ceres loads (glog, gflags, SuiteSparse, BLAS,
/// LAPACK, gfortran): asmc loads it only when the command is identify, so
/// no other command pays for loading those libraries at start-up. The
/// module uses the rest of asmc from the binary that loads it.

#include <cstddef>
#include <string>

#include "cli/commands.h"

namespace asmc::app {

/// Bumped whenever the table changes; asmc refuses a module of another.
inline constexpr int kIdentifyModuleAbi = 2;

struct IdentifyModule {
  int abi;
  std::size_t args_size;  ///< sizeof(IdentifyArgs) where the module was built
  int (*run)(const IdentifyArgs& args);
  std::string (*defaults)();  ///< {"defaults": the config's defaults document, "keys": its keys}, as JSON
};

/// Where `asmc identify` runs when the identification code is linked into
/// the program itself (the Python module): RunIdentify and
/// IdentifyConfigDefaults call these instead of loading the module.
void SetIdentifyRunner(int (*run)(const IdentifyArgs& args), std::string (*defaults)());

/// The command itself, and its config's defaults, inside the module.
int RunIdentifyHere(const IdentifyArgs& args);
std::string IdentifyDefaultsHere();

}  // namespace asmc::app

extern "C" {
/// The module's entry point.
const asmc::app::IdentifyModule* asmc_identify_module(void);
typedef const asmc::app::IdentifyModule* (*AsmcIdentifyEntry)(void);
}
