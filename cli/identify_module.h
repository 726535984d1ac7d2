#pragma once
/// `asmc identify` lives in a module of its own, libasmc_identify.so, with
/// Ceres and everything Ceres loads (glog, gflags, SuiteSparse, BLAS,
/// LAPACK, gfortran): asmc loads it only when the command is identify, so
/// no other command pays for loading those libraries at start-up. The
/// module uses the rest of asmc from the binary that loads it.

#include <cstddef>
#include <string>

#include "cli/commands.h"
#include "core/platform.h"
#include "core/reference_demand.h"

namespace asmc::app {

/// Bumped whenever the table changes; asmc refuses a module of another.
inline constexpr int kIdentifyModuleAbi = 3;

struct IdentifyModule {
  int abi;
  std::size_t args_size;  ///< sizeof(IdentifyArgs) where the module was built
  int (*run)(const IdentifyArgs& args);
  std::string (*defaults)();  ///< {"defaults": the config's defaults document, "keys": its keys}, as JSON
  /// The robot an identification config describes (ConfiguredRobot, commands.h).
  PlatformParams (*robot)(const std::string& config, const PlatformParams& start, RobotLimits* limits);
};

/// Where `asmc identify` runs when the identification code is linked into
/// the program itself (the Python module): RunIdentify and
/// IdentifyConfigDefaults call these instead of loading the module.
void SetIdentifyRunner(const IdentifyModule& linked);

/// The command itself, its config's defaults and the robot of a config, inside the module.
int RunIdentifyHere(const IdentifyArgs& args);
std::string IdentifyDefaultsHere();
PlatformParams ConfiguredRobotHere(const std::string& config, const PlatformParams& start, RobotLimits* limits);

}  // namespace asmc::app

extern "C" {
/// The module's entry point.
const asmc::app::IdentifyModule* asmc_identify_module(void);
typedef const asmc::app::IdentifyModule* (*AsmcIdentifyEntry)(void);
}
