/// `asmc excite`: the front end of the excite job (app/excite.h): the input
/// CSV, the scenario that records with it, and what it prints.

#include <iostream>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/run_output.h"
#include "cli/commands.h"

namespace asmc::app {

int RunExcite(const ExciteArgs& args) {
  if (args.out.empty()) throw InputError("--out: a path for the excitation CSV is required");
  std::vector<InputPath> inputs = ScenarioInputs(args.job.request);
  inputs.push_back({"--config", args.job.config});
  CheckOutputs({{"--out", args.out}, {"--scenario-out", args.scenario_out}}, inputs);
  const ExciteSummary s = ExciteJob(args.job);
  OutputTransaction outputs;
  WriteTextAtomically(args.out, s.Csv());
  if (!args.scenario_out.empty()) WriteJson(args.scenario_out, s.ScenarioDocument());
  outputs.Commit();
  if (!args.quiet)
    std::cout << s.Text() << "  wrote " << args.out
              << (args.scenario_out.empty() ? "" : ", " + args.scenario_out + " (asmc simulate --scenario " +
                                                       args.scenario_out + " --record-log LOG records with it)")
              << "\n";
  return kExitOk;
}

}  // namespace asmc::app
