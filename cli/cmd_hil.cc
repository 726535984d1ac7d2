// asmc plant-server and asmc hil (docs/deploy.md, "Hardware in the loop"):
// the plant of a gain file's conditions in real time (deploy/hil_plant.h),
// exchanging state and torque with a controller process over UDP, and the
// report of how the loop kept its deadlines and tracked beside the offline
// simulation.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include "cli/commands.h"
#include "app/errors.h"
#include "app/file_io.h"
#include "app/meter.h"
#include "app/signals.h"
#include "app/run_output.h"
#include "app/scenario_io.h"
#include "core/scenario.h"
#include "deploy/hil_plant.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

nlohmann::json Percentiles(const std::vector<double>& us) {
  return {{"p50", deploy::Percentile(us, 0.5)},
          {"p90", deploy::Percentile(us, 0.9)},
          {"p99", deploy::Percentile(us, 0.99)},
          {"p999", deploy::Percentile(us, 0.999)},
          {"max", us.empty() ? std::nan("") : *std::max_element(us.begin(), us.end())}};
}

nlohmann::json Report(const deploy::PlantSession& s, const Scenario& sc, double rate, double duration,
                      const std::string& gains) {
  // The offline simulation of the same conditions at the same rate.
  Scenario offline = sc;
  offline.simulation.duration = duration;
  offline.simulation.control_period = 1.0 / rate;
  const RunResult sim = RunScenario(offline);
  nlohmann::json j;
  j["format"] = "asmc-hil/1";
  j["gains"] = gains;
  j["rate_hz"] = rate;
  j["duration_s"] = duration;
  j["steps"] = s.steps;
  j["packets"] = {{"states_sent", s.sent},
                  {"torques_on_time", s.on_time},
                  {"torques_late", s.late},
                  {"malformed", s.bad},
                  {"steps_holding_the_last_torque", s.held},
                  {"lost", std::max(0L, s.sent - s.on_time - s.late)}};
  j["deadline_misses"] = {{"controller", s.held},
                          {"controller_fraction", s.steps > 0 ? static_cast<double>(s.held) / s.steps : 0.0},
                          {"plant_wakeups_late_by_over_a_tenth_of_the_period", s.wake_misses}};
  j["round_trip_us"] = Percentiles(s.rtt_us);
  j["wakeup_lateness_us"] = Percentiles(s.wake_us);
  std::ifstream load("/proc/loadavg");
  double load1 = 0.0;
  load >> load1;
  j["load_average_1min"] = load1;
  j["hil"] = {{"diverged", s.diverged},
              {"tail_rms_error_m", s.tail_n > 0 ? std::sqrt(s.tail_sq / s.tail_n) : std::nan("")},
              {"max_error_m", s.max_error},
              {"torque_rms_nm", s.steps > 0 ? std::sqrt(s.torque_sq / (2.0 * s.steps)) : std::nan("")}};
  j["offline"] = {{"diverged", sim.metrics.diverged},
                  {"tail_rms_error_m", sim.metrics.tail_rms_error},
                  {"max_error_m", sim.metrics.max_error},
                  {"torque_rms_nm", sim.metrics.torque_rms}};
  return j;
}

std::string Markdown(const nlohmann::json& j) {
  std::ostringstream m;
  auto num = [](const nlohmann::json& v) {
    std::ostringstream os;
    os.precision(4);
    if (v.is_number())
      os << v.get<double>();
    else
      os << v.dump();
    return os.str();
  };
  m << "# Hardware in the loop: " << j["gains"].get<std::string>() << "\n\n"
    << j["duration_s"].get<double>() << " s at " << j["rate_hz"].get<double>() << " Hz over UDP on loopback, "
    << "load average " << num(j["load_average_1min"]) << ".\n\n"
    << "| | HIL | offline simulation |\n|---|---|---|\n"
    << "| tail RMS error [m] | " << num(j["hil"]["tail_rms_error_m"]) << " | "
    << num(j["offline"]["tail_rms_error_m"]) << " |\n| max error [m] | " << num(j["hil"]["max_error_m"])
    << " | " << num(j["offline"]["max_error_m"]) << " |\n| torque RMS [N m] | "
    << num(j["hil"]["torque_rms_nm"]) << " | " << num(j["offline"]["torque_rms_nm"])
    << " |\n\n| timing | p50 | p99 | p99.9 | max |\n|---|---|---|---|---|\n";
  for (const char* k : {"round_trip_us", "wakeup_lateness_us"})
    m << "| " << k << " | " << num(j[k]["p50"]) << " | " << num(j[k]["p99"]) << " | " << num(j[k]["p999"])
      << " | " << num(j[k]["max"]) << " |\n";
  m << "\nSteps holding the last torque (controller deadline misses): "
    << j["deadline_misses"]["controller"].get<long>() << " of " << j["steps"].get<long>() << "; late torques "
    << j["packets"]["torques_late"].get<long>() << ", lost " << j["packets"]["lost"].get<long>() << ".\n";
  return m.str();
}

void WriteReport(const nlohmann::json& j, const std::string& out, const std::string& markdown) {
  OutputTransaction outputs;
  WriteJson(out, j);
  if (!markdown.empty()) WriteTextAtomically(markdown, Markdown(j));
  outputs.Commit();
}

}  // namespace

int RunPlantServer(const PlantServerArgs& args) {
  if (args.request.gains_file.empty())
    throw InputError("--gains: the gain file whose conditions set the plant");
  if (args.out.empty()) throw InputError("--out: a path for the report is required");
  CheckOutputs({{"--out", args.out}, {"--markdown", args.markdown}}, ScenarioInputs(args.request));
  const LoadedScenario loaded = LoadScenario(args.request);
  const StopOnSignal stop_on_signal;  // SIGINT or SIGTERM ends the session cleanly, no report
  int port = 0;
  const int fd = deploy::BindLoopback(static_cast<int>(args.port), &port);
  if (!args.quiet)
    std::cout << "plant server on 127.0.0.1:" << port << ", waiting for a controller" << std::endl;
  sockaddr_in client{};
  deploy::AwaitHello(fd, args.wait, &client);
  Meter meter("plant-server", "steps", std::lround(args.duration * args.rate), args.quiet);
  const deploy::PlantSession s = deploy::RunPlantSession(fd, loaded.scenario, args.rate, args.duration,
                                                         client, [&](long k) { meter.Set(k); },
                                                         stop_on_signal.flag());
  meter.Finish();
  close(fd);
  if (s.stopped) throw Stopped();
  WriteReport(Report(s, loaded.scenario, args.rate, args.duration, args.request.gains_file), args.out,
              args.markdown);
  if (!args.quiet) std::cout << "wrote " << args.out << "\n";
  return kExitOk;
}

int RunHil(const HilArgs& args) {
  if (args.request.gains_file.empty())
    throw InputError("--gains: the gain set to run in the loop is required");
  if (args.out.empty()) throw InputError("--out: a path for the report is required");
  std::vector<InputPath> inputs = ScenarioInputs(args.request);
  inputs.push_back({"--client-source", args.client_source});
  CheckOutputs({{"--out", args.out}, {"--markdown", args.markdown}}, inputs);
  if (!fs::is_regular_file(args.client_source))
    throw InputError("--client-source: " + args.client_source +
                     " is not a file (examples/hil/asmc_hil_client.c)");
  const LoadedScenario loaded = LoadScenario(args.request);
  // The controller: exported into a scratch folder, built with the system's C compiler.
  std::string scratch = (fs::temp_directory_path() / "asmc-hil.XXXXXX").string();
  if (!mkdtemp(scratch.data()))
    throw InputError("cannot make a scratch folder under " + fs::temp_directory_path().string() + ": " +
                     std::strerror(errno));
  const fs::path dir(scratch);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};
  const StopOnSignal stop_on_signal;  // SIGINT or SIGTERM ends the session cleanly: no report, no scratch left
  ExportArgs ex;
  ex.request = args.request;
  ex.out_dir = (dir / "ctl").string();
  ex.replay_duration = 0.1;
  ex.quiet = true;
  RunExport(ex);
  const std::string client = (dir / "client").string();
  const std::string build = "cc -std=c99 -O2 -DASMC_REAL=" + args.real + " -I" + ex.out_dir + " '" +
                            args.client_source + "' -lm -o " + client + " 2>" + (dir / "cc.log").string();
  if (std::system(build.c_str()) != 0)
    throw InputError("cannot build the HIL client with cc (a C compiler is needed): see " +
                     args.client_source);
  int port = 0;
  const int fd = deploy::BindLoopback(0, &port);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd);
    const std::string port_text = std::to_string(port);
    execl(client.c_str(), client.c_str(), "127.0.0.1", port_text.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  sockaddr_in peer{};
  deploy::PlantSession s;
  try {
    deploy::AwaitHello(fd, 10.0, &peer);
    Meter meter("hil", "steps", std::lround(args.duration * args.rate), args.quiet);
    s = deploy::RunPlantSession(fd, loaded.scenario, args.rate, args.duration, peer,
                                [&](long k) { meter.Set(k); }, stop_on_signal.flag());
    meter.Finish();
  } catch (...) {
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
    close(fd);
    throw;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  close(fd);
  if (s.stopped) throw Stopped();
  nlohmann::json j = Report(s, loaded.scenario, args.rate, args.duration, args.request.gains_file);
  j["client"] = {{"source", args.client_source},
                 {"real", args.real},
                 {"exit_status", WIFEXITED(status) ? WEXITSTATUS(status) : -1}};
  WriteReport(j, args.out, args.markdown);
  if (!args.quiet) {
    std::cout << "hil: " << args.duration << " s at " << args.rate << " Hz; round trip p50 "
              << j["round_trip_us"]["p50"].get<double>() << " us, p99 "
              << j["round_trip_us"]["p99"].get<double>() << " us; " << s.held << " of " << s.steps
              << " steps held the last torque; tail RMS error " << j["hil"]["tail_rms_error_m"].dump()
              << " m (offline " << j["offline"]["tail_rms_error_m"].dump() << " m)\n  wrote " << args.out
              << (args.markdown.empty() ? "" : ", " + args.markdown) << "\n";
  }
  return kExitOk;
}

}  // namespace asmc::app
