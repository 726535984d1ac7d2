// Whole jobs as a user runs them, in-process through the jobs of app/
// (app/jobs.h; the process start, the loading of the identify module and
// the writing of params.json are left out): identify on the shipped Husky
// FLOORING logs, with and without the leave-one-log-out spread.
//   build/release/benchmarks/asmc_job_bench --benchmark_repetitions=3

#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "app/errors.h"
#include "app/identify.h"

namespace {

/// identify on the first `logs` FLOORING runs, the spread on or off (args).
void BM_IdentifyHuskyFlooring(benchmark::State& state) {
  const int logs = static_cast<int>(state.range(0));
  const bool spread = state.range(1) != 0;
  const std::string data = ASMC_SOURCE_DIR "/data/borealtc-husky/FLOORING/";
  asmc::app::IdentifyOptions options;
  for (int k = 0; k < logs; ++k) options.logs.push_back(data + "pro_0" + std::to_string(k) + ".csv");
  options.config = ASMC_SOURCE_DIR "/scenarios/identify/husky.yaml";
  if (!spread) {
    const std::vector<asmc::app::OptionRow> rows = options.Rows();
    asmc::app::SetOption(rows, "spread", "none", {&options.keys, {}, {}});
  }
  for (auto _ : state) {
    try {
      const asmc::app::IdentifySummary s = asmc::app::IdentifyJob(options);
      benchmark::DoNotOptimize(s.Document());
    } catch (const std::exception& e) {
      state.SkipWithError((std::string("identify failed: ") + e.what()).c_str());
      break;
    }
  }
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
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
