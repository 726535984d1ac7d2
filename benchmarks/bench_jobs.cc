// Whole jobs as a user runs them, in-process through the command line's own
// option tables (cli/command_line.h; the process start and the loading of
// the identify module are left out): identify on the shipped Husky
// FLOORING logs, with and without the leave-one-log-out spread.
//   build/release/benchmarks/asmc_job_bench --benchmark_repetitions=3

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "cli/command_line.h"
#include "app/identify_module.h"

namespace {

namespace fs = std::filesystem;

/// identify on the first `logs` FLOORING runs, the spread on or off (args).
void BM_IdentifyHuskyFlooring(benchmark::State& state) {
  const int logs = static_cast<int>(state.range(0));
  const bool spread = state.range(1) != 0;
  const std::string data = ASMC_SOURCE_DIR "/data/borealtc-husky/FLOORING/";
  const fs::path out = fs::temp_directory_path() / ("asmc-job-bench-" + std::to_string(getpid()) + ".json");
  std::vector<std::string> args = {"identify"};
  for (int k = 0; k < logs; ++k) args.push_back(data + "pro_0" + std::to_string(k) + ".csv");
  for (const char* a : {"--config", ASMC_SOURCE_DIR "/scenarios/identify/husky.yaml", "-q"}) args.emplace_back(a);
  args.push_back("--out");
  args.push_back(out.string());
  if (!spread) {
    args.push_back("--spread");
    args.push_back("none");
  }
  for (auto _ : state) {
    if (asmc::app::RunArgs(args) != 0) state.SkipWithError("identify failed");
  }
  std::error_code ec;
  fs::remove(out, ec);
  state.counters["logs"] = logs;
  state.counters["spread"] = spread;
}
// Target: ten logs with the spread in at most 10 s on a 2-core machine.
BENCHMARK(BM_IdentifyHuskyFlooring)
    ->ArgNames({"logs", "spread"})
    ->Args({10, 1})
    ->Args({10, 0})
    ->Args({2, 0})
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  // The identification code is linked in: identify runs here, not in the module.
  asmc::app::SetIdentifyRunner(*asmc_identify_module());
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
