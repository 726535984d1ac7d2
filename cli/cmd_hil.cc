// asmc plant-server and asmc hil (docs/deploy.md, "Hardware in the loop"):
// the plant of a gain file's conditions in real time, exchanging state and
// torque with a controller process over UDP, and the report of how the
// loop kept its deadlines and tracked beside the offline simulation.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <vector>

#include "cli/commands.h"
#include "cli/errors.h"
#include "cli/file_io.h"
#include "cli/meter.h"
#ifdef ASMC_WITH_TUNING
#include "cli/job_io.h"  // StopOnSignal
#endif
#include "cli/run_output.h"
#include "cli/scenario_io.h"
#include "core/closed_loop.h"
#include "core/dynamics.h"
#include "core/scenario.h"
#include "core/simulator.h"
#include "core/stop.h"
#include "core/trajectory.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kHello = 0x4c48534d, kState = 0x5453534d, kTorque = 0x5154534d, kStop = 0x5053534d;
constexpr std::size_t kStateBytes = 112, kTorqueBytes = 32;

std::int64_t NowNs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

/// Sleeps until 300 us before `ns`, then spins to it: a timer's wake-up on
/// a loaded machine comes hundreds of microseconds late, a spin does not.
void SleepUntil(std::int64_t ns) {
  const std::int64_t early = ns - 300000;
  timespec t{static_cast<time_t>(early / 1000000000LL), static_cast<long>(early % 1000000000LL)};
  while (early > NowNs() && clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
  while (NowNs() < ns) {
  }
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

nlohmann::json Percentiles(const std::vector<double>& us) {
  return {{"p50", Percentile(us, 0.5)}, {"p90", Percentile(us, 0.9)}, {"p99", Percentile(us, 0.99)},
          {"p999", Percentile(us, 0.999)}, {"max", us.empty() ? std::nan("") : *std::max_element(us.begin(), us.end())}};
}

/// One real-time session of the plant: waits for a client's hello on
/// `fd`, then for `steps` control periods sends the state and applies the
/// torque that came back in time, else holds the last one.
struct Session {
  long sent = 0, on_time = 0, late = 0, bad = 0, held = 0, wake_misses = 0;
  std::vector<double> rtt_us, wake_us;
  double tail_sq = 0.0, max_error = 0.0, torque_sq = 0.0;
  long tail_n = 0, steps = 0;
  bool diverged = false;
  bool stopped = false;  ///< SIGINT or SIGTERM ended it early
};

/// The session in real time; `meter` shows its seconds on a terminal.
Session RunSession(int fd, const Scenario& sc, double rate, double duration, sockaddr_in* client, Meter& meter) {
  Session out;
  const double ts = 1.0 / rate;
  const long steps = std::lround(duration * rate);
  out.steps = steps;
  const WheelModel<double> plant = MakeWheelModel(sc.plant);
  const WheelModel<double> after = MakeWheelModel(AfterEvents(sc.plant, sc.simulation.events));
  // The sensors, the drive and the events as the simulator has them; the
  // law's part of the state is unused.
  LoopConfig side;
  side.SetPlantSide(sc.simulation);
  const LoopTiming<double> timing = MakeTiming(side, ts, duration, 1, sc.simulation.events);
  LoopState<double, SmcLaw> carried;
  for (int k = 0; k < kMaxDelay; ++k) carried.pending[k][0] = carried.pending[k][1] = 0.0;
  for (int i = 0; i < 2; ++i) {
    carried.ticks[i] = carried.slew[i] = carried.drive[i] = 0.0;
    carried.speed[i] = sc.initial.omega[i];
  }
  const auto trajectory = MakeTrajectory(sc.trajectory);
  double x[kStateSize] = {sc.initial.x, sc.initial.y, sc.initial.phi, 0.0, 0.0, sc.initial.omega[0],
                          sc.initial.omega[1]};
  std::mt19937_64 rng(sc.simulation.noise.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const NoiseOptions& noise = sc.simulation.noise;
  double applied[2] = {0.0, 0.0};
  const int substeps = std::max(1, sc.simulation.substeps);
  unsigned char buf[256];
  const std::int64_t period_ns = std::llround(ts * 1e9);
  const std::int64_t start = NowNs() + 2 * period_ns;
  for (long k = 0; k < steps; ++k) {
    if (StopRequested()) {
      out.stopped = true;
      out.steps = k;
      break;
    }
    if (k % 64 == 0) meter.Set(k);
    const std::int64_t deadline = start + k * period_ns;
    SleepUntil(deadline);
    const std::int64_t wake = NowNs();
    out.wake_us.push_back(static_cast<double>(wake - deadline) * 1e-3);
    if (wake - deadline > period_ns / 10) ++out.wake_misses;
    const double t = static_cast<double>(k) * ts;
    const ReferencePoint ref = trajectory->Eval(t);
    // The tracking error of the look-ahead point, as the metrics define it.
    const double e0 = x[kX] + sc.plant.d * std::cos(x[kPhi]) - ref.p[0];
    const double e1 = x[kY] + sc.plant.d * std::sin(x[kPhi]) - ref.p[1];
    const double en = std::hypot(e0, e1);
    if (!std::isfinite(en) || en > sc.simulation.divergence_bound) {
      out.diverged = true;
      out.steps = k;
      break;
    }
    out.max_error = std::max(out.max_error, en);
    if (t >= duration * 2.0 / 3.0) out.tail_sq += en * en, ++out.tail_n;
    // Measure, with the conditions' sensor noise, and send.
    double read[kStateSize];
    for (int j = 0; j < kStateSize; ++j) read[j] = x[j];
    const double sd[5] = {noise.position, noise.position, noise.heading, noise.wheel_speed, noise.wheel_speed};
    const int channel[5] = {kX, kY, kPhi, kOmega1, kOmega2};
    for (int j = 0; j < 5; ++j)
      if (sd[j] > 0.0) read[channel[j]] += sd[j] * gauss(rng);
    // The encoders count the plant's true wheel angles.
    carried.n = static_cast<double>(k);
    for (int j = 0; j < kStateSize; ++j) carried.x[j] = x[j];
    if (side.encoder) ReadEncoders(side, timing, carried, read);
    double meas[5];
    for (int j = 0; j < 5; ++j) meas[j] = read[channel[j]];
    const std::uint32_t seq = static_cast<std::uint32_t>(k);
    const std::int64_t sent_ns = NowNs();
    std::memcpy(buf, &kState, 4);
    std::memcpy(buf + 4, &seq, 4);
    std::memcpy(buf + 8, &t, 8);
    std::memcpy(buf + 16, &sent_ns, 8);
    std::memcpy(buf + 24, &ts, 8);
    std::memcpy(buf + 32, meas, sizeof meas);
    const double r6[6] = {ref.p[0], ref.p[1], ref.v[0], ref.v[1], ref.a[0], ref.a[1]};
    std::memcpy(buf + 72, r6, sizeof r6);
    sendto(fd, buf, kStateBytes, 0, reinterpret_cast<sockaddr*>(client), sizeof *client);
    ++out.sent;
    // Wait for this step's torque until the next deadline; older ones are late.
    bool got = false;
    double tau[2] = {applied[0], applied[1]};
    for (;;) {
      const std::int64_t left = start + (k + 1) * period_ns - NowNs();
      if (left <= 0 || got) break;
      pollfd p{fd, POLLIN, 0};
      timespec wait{static_cast<time_t>(left / 1000000000LL), static_cast<long>(left % 1000000000LL)};
      if (ppoll(&p, 1, &wait, nullptr) <= 0) break;
      const ssize_t n = recv(fd, buf, sizeof buf, 0);
      const std::int64_t arrived = NowNs();
      std::uint32_t magic = 0, rseq = 0;
      if (n != static_cast<ssize_t>(kTorqueBytes)) {
        ++out.bad;
        continue;
      }
      std::memcpy(&magic, buf, 4);
      std::memcpy(&rseq, buf + 4, 4);
      double rtau[2];
      std::memcpy(rtau, buf + 16, sizeof rtau);
      if (magic != kTorque || !std::isfinite(rtau[0]) || !std::isfinite(rtau[1])) {
        ++out.bad;
        continue;
      }
      if (rseq != seq) {
        ++out.late;
        continue;
      }
      out.rtt_us.push_back(static_cast<double>(arrived - sent_ns) * 1e-3);
      tau[0] = rtau[0];
      tau[1] = rtau[1];
      got = true;
      ++out.on_time;
    }
    if (!got) ++out.held;
    // A drive holds the last torque when none comes in time; the delay,
    // the limit, the rate limit and the lag apply as in the simulator.
    DriveTorque(side, timing, tau, carried, applied);
    for (int i = 0; i < 2; ++i) out.torque_sq += applied[i] * applied[i];
    const WheelModel<double> now = side.events ? PlantAt(plant, after, timing, t) : plant;
    for (int j = 0; j < substeps; ++j) Rk4Step(now, x, applied, ts / substeps);
  }
  // Stragglers after the end count as late.
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 20) <= 0) break;
    if (recv(fd, buf, sizeof buf, 0) == static_cast<ssize_t>(kTorqueBytes)) ++out.late;
  }
  std::uint32_t stop[2] = {kStop, 0};
  for (int k = 0; k < 3; ++k) sendto(fd, stop, sizeof stop, 0, reinterpret_cast<sockaddr*>(client), sizeof *client);
  return out;
}

/// Binds a UDP socket on 127.0.0.1 (port 0: any free port).
int BindLoopback(int port, int* bound) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw InputError(std::string("cannot open a UDP socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const std::string why = std::strerror(errno);
    close(fd);
    throw InputError("--port: cannot bind 127.0.0.1:" + std::to_string(port) + " (" + why + ")");
  }
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  *bound = ntohs(a.sin_port);
  return fd;
}

/// Waits up to `seconds` for a client's hello; its address in `client`.
void AwaitHello(int fd, double seconds, sockaddr_in* client) {
  const std::int64_t until = NowNs() + static_cast<std::int64_t>(seconds * 1e9);
  unsigned char buf[64];
  for (;;) {
    const std::int64_t left = until - NowNs();
    pollfd p{fd, POLLIN, 0};
    if (left <= 0 || poll(&p, 1, static_cast<int>(left / 1000000) + 1) <= 0)
      throw InputError("no controller said hello within " + std::to_string(static_cast<int>(seconds)) +
                       " s (docs/deploy.md gives the wire format)");
    socklen_t len = sizeof *client;
    const ssize_t n = recvfrom(fd, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(client), &len);
    std::uint32_t magic = 0;
    if (n == 8) std::memcpy(&magic, buf, 4);
    if (magic == kHello) return;
  }
}

nlohmann::json Report(const Session& s, const Scenario& sc, double rate, double duration,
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
  j["packets"] = {{"states_sent", s.sent},   {"torques_on_time", s.on_time}, {"torques_late", s.late},
                  {"malformed", s.bad},      {"steps_holding_the_last_torque", s.held},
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
    if (v.is_number()) os << v.get<double>(); else os << v.dump();
    return os.str();
  };
  m << "# Hardware in the loop: " << j["gains"].get<std::string>() << "\n\n"
    << j["duration_s"].get<double>() << " s at " << j["rate_hz"].get<double>() << " Hz over UDP on loopback, "
    << "load average " << num(j["load_average_1min"]) << ".\n\n"
    << "| | HIL | offline simulation |\n|---|---|---|\n"
    << "| tail RMS error [m] | " << num(j["hil"]["tail_rms_error_m"]) << " | " << num(j["offline"]["tail_rms_error_m"])
    << " |\n| max error [m] | " << num(j["hil"]["max_error_m"]) << " | " << num(j["offline"]["max_error_m"])
    << " |\n| torque RMS [N m] | " << num(j["hil"]["torque_rms_nm"]) << " | " << num(j["offline"]["torque_rms_nm"])
    << " |\n\n| timing | p50 | p99 | p99.9 | max |\n|---|---|---|---|---|\n";
  for (const char* k : {"round_trip_us", "wakeup_lateness_us"})
    m << "| " << k << " | " << num(j[k]["p50"]) << " | " << num(j[k]["p99"]) << " | " << num(j[k]["p999"]) << " | "
      << num(j[k]["max"]) << " |\n";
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
  if (args.request.gains_file.empty()) throw InputError("--gains: the gain file whose conditions set the plant");
  if (args.out.empty()) throw InputError("--out: a path for the report is required");
  CheckOutputs({{"--out", args.out}, {"--markdown", args.markdown}}, ScenarioInputs(args.request));
  const LoadedScenario loaded = LoadScenario(args.request);
#ifdef ASMC_WITH_TUNING
  const StopOnSignal stop_on_signal;  // SIGINT or SIGTERM ends the session cleanly, no report
#endif
  int port = 0;
  const int fd = BindLoopback(static_cast<int>(args.port), &port);
  if (!args.quiet) std::cout << "plant server on 127.0.0.1:" << port << ", waiting for a controller" << std::endl;
  sockaddr_in client{};
  AwaitHello(fd, args.wait, &client);
  Meter meter("plant-server", "steps", std::lround(args.duration * args.rate), args.quiet);
  const Session s = RunSession(fd, loaded.scenario, args.rate, args.duration, &client, meter);
  meter.Finish();
  close(fd);
  if (s.stopped) throw Stopped();
  WriteReport(Report(s, loaded.scenario, args.rate, args.duration, args.request.gains_file), args.out, args.markdown);
  if (!args.quiet) std::cout << "wrote " << args.out << "\n";
  return kExitOk;
}

int RunHil(const HilArgs& args) {
  if (args.request.gains_file.empty()) throw InputError("--gains: the gain set to run in the loop is required");
  if (args.out.empty()) throw InputError("--out: a path for the report is required");
  std::vector<InputPath> inputs = ScenarioInputs(args.request);
  inputs.push_back({"--client-source", args.client_source});
  CheckOutputs({{"--out", args.out}, {"--markdown", args.markdown}}, inputs);
  if (!fs::is_regular_file(args.client_source))
    throw InputError("--client-source: " + args.client_source + " is not a file (examples/hil/asmc_hil_client.c)");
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
#ifdef ASMC_WITH_TUNING
  const StopOnSignal stop_on_signal;  // SIGINT or SIGTERM ends the session cleanly: no report, no scratch left
#endif
  ExportArgs ex;
  ex.request = args.request;
  ex.out_dir = (dir / "ctl").string();
  ex.replay_duration = 0.1;
  ex.quiet = true;
  RunExport(ex);
  const std::string client = (dir / "client").string();
  const std::string build = "cc -std=c99 -O2 -DASMC_REAL=" + args.real + " -I" + ex.out_dir + " '" +
                            args.client_source + "' -lm -o " + client +
                            " 2>" + (dir / "cc.log").string();
  if (std::system(build.c_str()) != 0)
    throw InputError("cannot build the HIL client with cc (a C compiler is needed): see " + args.client_source);
  int port = 0;
  const int fd = BindLoopback(0, &port);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd);
    const std::string port_text = std::to_string(port);
    execl(client.c_str(), client.c_str(), "127.0.0.1", port_text.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  sockaddr_in peer{};
  Session s;
  try {
    AwaitHello(fd, 10.0, &peer);
    Meter meter("hil", "steps", std::lround(args.duration * args.rate), args.quiet);
    s = RunSession(fd, loaded.scenario, args.rate, args.duration, &peer, meter);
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
              << j["round_trip_us"]["p50"].get<double>() << " us, p99 " << j["round_trip_us"]["p99"].get<double>()
              << " us; " << s.held << " of " << s.steps << " steps held the last torque; tail RMS error "
              << j["hil"]["tail_rms_error_m"].dump() << " m (offline " << j["offline"]["tail_rms_error_m"].dump()
              << " m)\n  wrote " << args.out << (args.markdown.empty() ? "" : ", " + args.markdown) << "\n";
  }
  return kExitOk;
}

}  // namespace asmc::app
