/// `asmc stress`: the front end of the stress job (app/stress.h): its
/// report, the markdown summary, the trace, the worst member's figures, the
/// HTML page and what it prints.

#include <cstdio>
#include <iostream>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/job_io.h"
#include "app/run_output.h"
#include "app/signals.h"
#include "cli/commands.h"
#include "cli/plot.h"
#include "cli/report.h"
#include "cli/terminal.h"
#include "cluster/cluster.h"

namespace asmc::app {

int RunStress(const StressArgs& args) {
  const StressOptions& job = args.job;
  cluster::SetRecovery(job.checkpoint.empty()
                           ? "the job keeps nothing (--checkpoint FILE keeps its evaluations); run it again"
                           : "the checkpoint keeps the evaluations it recorded before (resume with --resume)");
  if (job.gains.empty()) throw InputError("--gains: a gain file is required");
  if (job.resume && job.checkpoint.empty()) throw InputError("--resume: needs --checkpoint FILE to resume from");
  const std::string trace = args.trace.empty() && !args.out.empty() ? Beside(args.out, ".trace.csv") : args.trace;
  std::vector<InputPath> inputs = ScenarioInputs(job.request);
  inputs.push_back({"--gains", job.gains});
  inputs.push_back({"--config", job.config});
  CheckOutputs({{"--out", args.out},
                {"--markdown", args.markdown},
                {"--plot", args.plot_dir, true},
                {"--checkpoint", job.checkpoint},
                {"--report", args.report},
                {args.trace.empty() ? "--out" : "--trace", trace, false, {}, args.trace.empty() ? args.out : ""},
                {args.trace.empty() ? "--out" : "--trace", trace.empty() ? trace : TraceFigure(trace), false, {},
                 args.trace.empty() ? args.out : args.trace}},
               inputs);
  const StopOnSignal signals;
  const StressSummary s = StressJob(job, TerminalHooks(args.quiet, signals.flag()));
  const Scenario& sc = s.loaded.scenario;
  const nlohmann::json j = s.Document();
  OutputTransaction outputs;  // every output, or none (the job wrote the checkpoint)
  if (!args.out.empty()) WriteJson(args.out, j);
  {
    ReportInputs page;
    page.stress = j;
    WriteJobReport(args.report, "stress", page);
  }
  if (!args.markdown.empty()) WriteTextAtomically(args.markdown, s.Markdown());
  if (!trace.empty())
    WriteTrace(trace, TraceFigure(trace), s.result.variable_names, s.result.lower, s.result.upper,
               {s.result.search.records}, "job", true);
  if (!args.plot_dir.empty())
    PlotRun(s.WorstRun(), args.plot_dir,
            sc.name + " worst case (" + sc.controller.type + ", " + ToString(sc.controller.switching) + ")",
            GainBounds::Of(sc.controller));
  outputs.Commit();
  const bool interrupted = signals.signal() != 0;
  if (!args.quiet) {
    std::cout << s.Text();
    std::string wrote;
    for (const std::string& f : {args.out, args.markdown, args.report, trace, trace.empty() ? trace : TraceFigure(trace),
                                 args.plot_dir, job.checkpoint})
      if (!f.empty()) wrote += (wrote.empty() ? "" : ", ") + f;
    if (!wrote.empty()) std::cout << "  wrote:         " << wrote << "\n";
    std::cout.flush();
  }
  if (interrupted) {
    std::cerr << "asmc: stress stopped by " << signals.SignalName() << "; the worst case so far"
              << (job.checkpoint.empty() ? " is written" : " and the checkpoint are written") << "\n";
    return signals.ExitStatus();
  }
  return kExitOk;
}

}  // namespace asmc::app
