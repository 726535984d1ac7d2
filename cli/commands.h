#pragma once
/// The subcommands of `asmc`. Each returns the process exit code and throws
/// InputError for bad input (reported by main as one line, exit 2).

#include <string>
#include <vector>

#include "cli/scenario_io.h"

namespace asmc::app {

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitDiverged = 3;  ///< the run finished but diverged

struct SimulateArgs {
  ScenarioRequest request;
  std::string out_csv;
  std::string metrics_json;
  std::string plot_dir;
  bool quiet = false;
};
int RunSimulate(const SimulateArgs& args);

struct ReproduceArgs {
  std::string out_dir = "output/paper";
  double sat_width = 0.05;
  int threads = 0;
  bool quiet = false;
};
int RunReproduce(const ReproduceArgs& args);

}  // namespace asmc::app
