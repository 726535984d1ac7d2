// asmc plant-server and asmc hil: the front ends of the real-time jobs
// (app/hil.h): their reports and what they print.

#include <iostream>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/run_output.h"
#include "app/signals.h"
#include "cli/commands.h"
#include "cli/terminal.h"

namespace asmc::app {
namespace {

void WriteReport(const HilSummary& s, const std::string& out, const std::string& markdown) {
  OutputTransaction outputs;
  WriteJson(out, s.document);
  if (!markdown.empty()) WriteTextAtomically(markdown, s.Markdown());
  outputs.Commit();
}

}  // namespace

int RunPlantServer(const PlantServerArgs& args) {
  if (args.job.request.gains_file.empty()) throw InputError("--gains: the gain file whose conditions set the plant");
  if (args.out.empty()) throw InputError("--out: a path for the report is required");
  CheckOutputs({{"--out", args.out}, {"--markdown", args.markdown}}, ScenarioInputs(args.job.request));
  const StopOnSignal stop_on_signal;  // SIGINT or SIGTERM ends the session cleanly, no report
  const HilSummary s = PlantServerJob(args.job, TerminalHooks(args.quiet, stop_on_signal.flag()), [&](int port) {
    if (!args.quiet) std::cout << "plant server on 127.0.0.1:" << port << ", waiting for a controller" << std::endl;
  });
  WriteReport(s, args.out, args.markdown);
  if (!args.quiet) std::cout << "wrote " << args.out << "\n";
  return kExitOk;
}

int RunHil(const HilArgs& args) {
  if (args.job.request.gains_file.empty()) throw InputError("--gains: the gain set to run in the loop is required");
  if (args.out.empty()) throw InputError("--out: a path for the report is required");
  std::vector<InputPath> inputs = ScenarioInputs(args.job.request);
  inputs.push_back({"--client-source", args.job.client_source});
  CheckOutputs({{"--out", args.out}, {"--markdown", args.markdown}}, inputs);
  const StopOnSignal stop_on_signal;  // SIGINT or SIGTERM ends the session cleanly: no report, no scratch left
  const HilSummary s = HilJob(args.job, TerminalHooks(args.quiet, stop_on_signal.flag()));
  WriteReport(s, args.out, args.markdown);
  if (!args.quiet) {
    const nlohmann::json& j = s.document;
    std::cout << "hil: " << args.job.duration << " s at " << args.job.rate << " Hz; round trip p50 "
              << j["round_trip_us"]["p50"].get<double>() << " us, p99 " << j["round_trip_us"]["p99"].get<double>()
              << " us; " << s.held << " of " << s.steps << " steps held the last torque; tail RMS error "
              << j["hil"]["tail_rms_error_m"].dump() << " m (offline " << j["offline"]["tail_rms_error_m"].dump()
              << " m)\n  wrote " << args.out << (args.markdown.empty() ? "" : ", " + args.markdown) << "\n";
  }
  return kExitOk;
}

}  // namespace asmc::app
