// asmc plant-server and asmc hil: the front ends of the real-time jobs
// (app/hil.h): their reports and what they print.

#include <cmath>
#include <iostream>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/run_output.h"
#include "app/signals.h"
#include "cli/commands.h"
#include "core/format.h"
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
    // Four digits; a figure the session could not measure says so.
    auto figure = [](const nlohmann::json& v, const std::string& unit) {
      return v.is_number() && std::isfinite(v.get<double>()) ? FormatNumber(v.get<double>(), 4) + " " + unit
                                                              : std::string("not measured");
    };
    const nlohmann::json& rt = j["round_trip_us"];
    std::cout << "hil: " << args.job.duration << " s at " << args.job.rate << " Hz; round trip "
              << (rt["p50"].is_number() && std::isfinite(rt["p50"].get<double>())
                      ? "p50 " + figure(rt["p50"], "us") + ", p99 " + figure(rt["p99"], "us")
                      : std::string("not measured (no reply came back)"))
              << "; " << s.held << " of " << s.steps << " steps held the last torque; tail RMS error "
              << figure(j["hil"]["tail_rms"], "m") << " (offline " << figure(j["offline"]["tail_rms"], "m")
              << ")\n  wrote " << args.out << (args.markdown.empty() ? "" : ", " + args.markdown) << "\n";
  }
  return kExitOk;
}

}  // namespace asmc::app
