// asmc simulate: the front end of the simulate job (app/simulate.h): the
// files it writes, its figures and what it prints.

#include <iostream>

#include "app/file_io.h"
#include "app/run_output.h"
#include "cli/commands.h"
#include "cli/plot.h"
#include "cli/terminal.h"

namespace asmc::app {

int RunSimulate(const SimulateArgs& args) {
  CheckOutputs({{"--record-log", args.record_log},
                {"--out", args.out_csv},
                {"--metrics", args.metrics_json},
                {"--plot", args.plot_dir, true}},
               ScenarioInputs(args.job.request));
  SimulateOptions job = args.job;
  job.record = !args.record_log.empty();
  job.run = !job.record || !args.out_csv.empty() || !args.metrics_json.empty() || !args.plot_dir.empty();
  job.log = !args.out_csv.empty() || !args.plot_dir.empty();
  const SimulateSummary s = SimulateJob(job, TerminalHooks(args.quiet));
  const Scenario& sc = s.loaded.scenario;
  OutputTransaction outputs;  // every output, or none
  if (job.record) WriteRecordedLog(args.record_log, s.recorded);
  if (!args.out_csv.empty()) WriteLogCsv(args.out_csv, s.log, s.contact);
  if (!args.metrics_json.empty()) WriteJson(args.metrics_json, s.Document());
  if (!args.plot_dir.empty()) {
    const std::string title = sc.name + " (" + sc.controller.type + ", " + ToString(sc.controller.switching) + ")";
    PlotRun(s.log, args.plot_dir, title, GainBounds::Of(sc.controller));
    if (!s.contact.empty()) PlotPath(s.log, s.contact, sc.terrain, args.plot_dir, title);
  }
  outputs.Commit();
  if (!args.quiet) {
    if (job.record) std::cout << s.RecordedText(args.record_log);
    if (s.ran) std::cout << s.Text();
  }
  if (s.ran && s.result.metrics.diverged) {
    std::cerr << "asmc: the run diverged: " << s.result.metrics.divergence_reason << "\n";
    return kExitDiverged;
  }
  return kExitOk;
}

}  // namespace asmc::app
