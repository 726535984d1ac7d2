#include "app/hil.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "app/errors.h"
#include "app/export.h"
#include "app/file_io.h"
#include "app/meter.h"
#include "core/format.h"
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
  // Both the session and the offline run are on the scenario's engine.
  j["plant_engine"] = ToString(sc.contact.engine);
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
              {"tail_rms", s.tail_n > 0 ? std::sqrt(s.tail_sq / s.tail_n) : std::nan("")},
              {"max_error", s.max_error},
              {"torque_rms", s.steps > 0 ? std::sqrt(s.torque_sq / (2.0 * s.steps)) : std::nan("")}};
  j["offline"] = {{"diverged", sim.metrics.diverged},
                  {"tail_rms", sim.metrics.tail_rms},
                  {"max_error", sim.metrics.max_error},
                  {"torque_rms", sim.metrics.torque_rms}};
  j["final_wheel_speeds_rad_s"] = {s.final_speed[0], s.final_speed[1]};
  // The injected faults and what they did; the offline run, which has
  // none, is the healthy loop beside them.
  const FaultOptions& f = sc.faults;
  if (f.Any()) {
    const deploy::PlantSession::Faults& c = s.faults;
    j["faults"] = {{"injected",
                    {{"loss", f.loss},
                     {"jitter_s", f.jitter},
                     {"jitter_distribution", NameOf(kJitterNames, f.jitter_distribution)},
                     {"stale", f.stale},
                     {"freeze", {f.freeze_at, f.freeze_for}},
                     {"stick", {f.stick_at, f.stick_for}},
                     {"controller_stop_s", f.controller_stop},
                     {"on_miss", NameOf(kMissRuleNames, f.on_miss)},
                     {"decay_time_s", f.decay_time},
                     {"timeout_s", f.timeout}}},
                   {"counts",
                    {{"states_dropped", c.states_dropped},
                     {"torques_dropped", c.torques_dropped},
                     {"torques_after_controller_stop", c.torques_after_stop},
                     {"stale_states", c.stale},
                     {"frozen_states", c.frozen},
                     {"stuck_encoder_steps", c.stuck},
                     {"steps_zeroed", c.zeroed},
                     {"steps_decayed", c.decayed},
                     {"steps_after_timeout", c.timed_out},
                     {"jittered_states", c.jittered},
                     {"jitter_mean_us", c.jittered > 0 ? c.jitter_sum_us / c.jittered : 0.0},
                     {"jitter_max_us", c.jitter_max_us}}}};
  }
  return j;
}

}  // namespace

HilSummary PlantServerJob(const PlantServerOptions& options, const Hooks& hooks,
                          const std::function<void(int port)>& listening) {
  if (options.request.gains_file.empty()) throw InputError("--gains: the gain file whose conditions set the plant");
  if (Problem p = options.Validate()) throw InputError(p.Text());
  const LoadedScenario loaded = LoadScenario(options.request);
  deploy::CheckFaults(loaded.scenario.faults, options.rate);
  int port = 0;
  const int fd = deploy::BindLoopback(static_cast<int>(options.port), &port);
  if (listening) listening(port);
  sockaddr_in client{};
  deploy::PlantSession s;
  try {
    deploy::AwaitHello(fd, options.wait, &client);
    Meter meter(hooks, "plant-server", "steps", std::lround(options.duration * options.rate));
    s = deploy::RunPlantSession(fd, loaded.scenario, options.rate, options.duration, client,
                                [&](long k) { meter.Set(k); }, hooks.stop);
    meter.Finish();
  } catch (...) {
    close(fd);
    throw;
  }
  close(fd);
  if (s.stopped) throw Stopped();
  HilSummary out;
  out.document = Report(s, loaded.scenario, options.rate, options.duration, options.request.gains_file);
  out.held = s.held, out.steps = s.steps;
  return out;
}
namespace {

/// How long the client may take to exit after the session's stop.
constexpr double kClientExitSeconds = 5.0;

/// Waits up to `seconds` for the client to exit, then ends it (SIGTERM,
/// and SIGKILL a second later): a client that never exits never holds the
/// job. True when it exited by itself.
bool EndClient(pid_t pid, double seconds, int* status) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (;;) {
    if (waitpid(pid, status, WNOHANG) == pid) return true;
    if (std::chrono::steady_clock::now() >= until) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGTERM);
  const auto grace = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (std::chrono::steady_clock::now() < grace) {
    if (waitpid(pid, status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, status, 0);
  return false;
}

}  // namespace


HilSummary HilJob(const HilOptions& options, const Hooks& hooks) {
  if (options.request.gains_file.empty()) throw InputError("--gains: the gain set to run in the loop is required");
  if (Problem p = options.Validate()) throw InputError(p.Text());
  if (!fs::is_regular_file(options.client_source))
    throw InputError("--client-source: " + options.client_source + " is not a file (examples/hil/asmc_hil_client.c)");
  const LoadedScenario loaded = LoadScenario(options.request);
  deploy::CheckFaults(loaded.scenario.faults, options.rate);
  // The controller: exported into a scratch folder, built with the system's C compiler.
  const ScratchFolder scratch("hil");
  const fs::path dir(scratch.path());
  ExportOptions ex;
  ex.request = options.request;
  ex.replay_duration = 0.1;
  const ExportSummary exported = ExportJob(ex);
  const std::string ctl = (dir / "ctl").string();
  EnsureDirectory(ctl);
  WriteTextNow((fs::path(ctl) / "asmc_controller.h").string(), exported.header);
  const std::string client = (dir / "client").string();
  const std::string build = "cc -std=c99 -O2 -DASMC_REAL=" + options.real + " -I" + ctl + " '" +
                            options.client_source + "' -lm -o " + client + " 2>" + (dir / "cc.log").string();
  if (std::system(build.c_str()) != 0)
    throw InputError("cannot build the HIL client with cc (a C compiler is needed): see " + options.client_source);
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
    Meter meter(hooks, "hil", "steps", std::lround(options.duration * options.rate));
    s = deploy::RunPlantSession(fd, loaded.scenario, options.rate, options.duration, peer,
                                [&](long k) { meter.Set(k); }, hooks.stop);
    meter.Finish();
  } catch (...) {
    int ignored = 0;
    EndClient(pid, 0.0, &ignored);
    close(fd);
    throw;
  }
  int status = 0;
  const bool exited = EndClient(pid, kClientExitSeconds, &status);
  close(fd);
  if (s.stopped) throw Stopped();
  HilSummary out;
  out.document = Report(s, loaded.scenario, options.rate, options.duration, options.request.gains_file);
  out.document["client"] = {{"source", options.client_source},
                            {"real", options.real},
                            {"exit_status", WIFEXITED(status) ? WEXITSTATUS(status) : -1}};
  if (!exited)
    out.document["client"]["ended"] = "killed: it had not exited " + FormatNumber(kClientExitSeconds, 3) +
                                      " s after the session's stop";
  out.held = s.held, out.steps = s.steps;
  return out;
}

std::string HilSummary::Markdown() const {
  const nlohmann::json& j = document;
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
    << j["duration_s"].get<double>() << " s at " << j["rate_hz"].get<double>() << " Hz over UDP on loopback, plant engine "
    << j["plant_engine"].get<std::string>() << ", "
    << "load average " << num(j["load_average_1min"]) << ".\n\n"
    << "| | HIL | offline simulation |\n|---|---|---|\n"
    << "| tail RMS error [m] | " << num(j["hil"]["tail_rms"]) << " | "
    << num(j["offline"]["tail_rms"]) << " |\n| max error [m] | " << num(j["hil"]["max_error"])
    << " | " << num(j["offline"]["max_error"]) << " |\n| torque RMS [N m] | "
    << num(j["hil"]["torque_rms"]) << " | " << num(j["offline"]["torque_rms"])
    << " |\n\n| timing | p50 | p99 | p99.9 | max |\n|---|---|---|---|---|\n";
  for (const char* k : {"round_trip_us", "wakeup_lateness_us"})
    m << "| " << k << " | " << num(j[k]["p50"]) << " | " << num(j[k]["p99"]) << " | " << num(j[k]["p999"])
      << " | " << num(j[k]["max"]) << " |\n";
  m << "\nSteps holding the last torque (controller deadline misses): "
    << j["deadline_misses"]["controller"].get<long>() << " of " << j["steps"].get<long>() << "; late torques "
    << j["packets"]["torques_late"].get<long>() << ", lost " << j["packets"]["lost"].get<long>() << ".\n";
  if (j.contains("faults")) {
    m << "\n| injected fault | count |\n|---|---|\n";
    for (const auto& [key, value] : j["faults"]["counts"].items()) m << "| " << key << " | " << num(value) << " |\n";
    m << "\nThe offline simulation has none of these faults: it is the healthy loop beside the session.\n";
  }
  return m.str();
}


}  // namespace asmc::app
