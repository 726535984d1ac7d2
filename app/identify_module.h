#pragma once
/// The identify job lives in a module of its own, libasmc_identify.so, with
/// Ceres and everything Ceres loads (glog, gflags, SuiteSparse, BLAS,
/// LAPACK, gfortran): asmc loads it only when identification is asked for
/// (identify, excite --config, the help of identify), so no other command
/// pays for loading those libraries at start-up. The module uses the rest
/// of asmc from the binary that loads it. A program that links the
/// identification code itself (the Python package, the tests) registers it
/// with SetIdentifyRunner and loads nothing.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

#include "app/params_io.h"
#include "core/platform.h"

namespace asmc::app {

struct Hooks;
struct IdentifyOptions;   // app/identify.h
struct IdentifySummary;   // app/identify.h
struct IdentifyArgs;      // cli/commands.h: the command's flags, for the command line's own entry

/// Bumped whenever the table changes; asmc refuses a module of another.
inline constexpr int kIdentifyModuleAbi = 4;

struct IdentifyModule {
  int abi;
  std::size_t args_size;  ///< sizeof(IdentifyArgs) where the module was built
  int (*command)(const IdentifyArgs& args);  ///< `asmc identify`, whole (cli/cmd_identify.cc)
  /// {"defaults": the config's defaults document, "keys": its keys, "docs":
  /// its rows of the docs' key table}, as JSON
  std::string (*defaults)();
  /// The robot an identification config describes (ConfiguredRobot).
  PlatformParams (*robot)(const std::string& config, const PlatformParams& start, RobotLimits* limits);
  IdentifySummary (*job)(const IdentifyOptions& options, const Hooks& hooks);  ///< IdentifyJob
};

/// The module: the one registered with SetIdentifyRunner, else
/// libasmc_identify.so loaded from beside the program (or ../lib/asmc).
/// Throws InstallError (app/module.h) when it does not load or is of
/// another build.
const IdentifyModule& IdentifyModuleTable();
/// Where identification runs when its code is linked into the program
/// itself: IdentifyModuleTable returns `linked` and loads nothing.
void SetIdentifyRunner(const IdentifyModule& linked);

/// The robot an identification config describes (its geometry, Coulomb
/// width and parameter values, else identify's start values on `start`),
/// and its torque and speed limits (0 where it gives none).
PlatformParams ConfiguredRobot(const std::string& config, const PlatformParams& start, RobotLimits* limits);
/// The identification config's defaults document, keys and doc rows,
/// {"defaults", "keys", "docs"} (for identify's option table and
/// `asmc scenarios --keys --markdown --config identify`); empty when the
/// module does not load.
nlohmann::json IdentifyConfigDefaults();

}  // namespace asmc::app

extern "C" {
/// The module's entry point.
const asmc::app::IdentifyModule* asmc_identify_module(void);
typedef const asmc::app::IdentifyModule* (*AsmcIdentifyEntry)(void);
}
