#include <cstdio>
#include <iostream>

#include "cli/commands.h"
#include "app/file_io.h"
#include "app/meter.h"
#include "cli/plot.h"
#include "app/run_output.h"
#include "core/scenario.h"

namespace asmc::app {

int RunSimulate(const SimulateArgs& args) {
  CheckOutputs({{"--record-log", args.record_log},
                {"--out", args.out_csv},
                {"--metrics", args.metrics_json},
                {"--plot", args.plot_dir, true}},
               ScenarioInputs(args.request));
  const LoadedScenario loaded = LoadScenario(args.request);
  const Scenario& sc = loaded.scenario;
  OutputTransaction outputs;  // every output, or none
  if (!args.record_log.empty()) {
    const std::vector<LogSample> log = RecordScenarioLog(sc);
    WriteRecordedLog(args.record_log, log);
    if (!args.quiet)
      std::cout << "recorded " << log.size() << " samples (" << ToString(sc.record.excitation) << ", "
                << sc.record.sample_rate << " Hz, " << sc.record.duration << " s) of " << sc.name
                << "'s plant to " << args.record_log << "\n";
    if (args.out_csv.empty() && args.metrics_json.empty() && args.plot_dir.empty()) {
      outputs.Commit();
      return kExitOk;
    }
  }
  const bool want_log = !args.out_csv.empty() || !args.plot_dir.empty();
  std::vector<LogRow> log;
  Meter meter("simulate", "steps", 0, args.quiet);
  const ProgressHook progress = [&meter](long done, long total) {
    meter.SetTotal(total);
    meter.Set(done);
  };
  const RunResult result = RunScenario(sc, nullptr, 0, want_log ? &log : nullptr, nullptr, &progress);
  meter.Finish();

  if (!args.out_csv.empty()) WriteLogCsv(args.out_csv, log);
  if (!args.metrics_json.empty()) {
    nlohmann::json j;
    j["scenario"] = sc.name;
    j["source"] = loaded.source;
    j["controller"] = sc.controller.type;
    j["switching"] = ToString(sc.controller.switching);
    j["metrics"] = MetricsToJson(result.metrics);
    WriteJson(args.metrics_json, j);
  }
  if (!args.plot_dir.empty()) {
    const GainBounds bounds = GainBounds::Of(sc.controller);
    PlotRun(log, args.plot_dir, sc.name + " (" + sc.controller.type + ", " + ToString(sc.controller.switching) + ")",
            bounds);
  }
  outputs.Commit();
  if (!args.quiet) {
    std::cout << "scenario " << sc.name << " (" << loaded.source << "), controller "
              << sc.controller.type << ", switching " << ToString(sc.controller.switching) << "\n"
              << FormatMetrics(result.metrics);
  }
  if (result.metrics.diverged) {
    std::cerr << "asmc: the run diverged: " << result.metrics.divergence_reason << "\n";
    return kExitDiverged;
  }
  return kExitOk;
}

}  // namespace asmc::app
