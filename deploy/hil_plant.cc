// The plant side of a hardware-in-the-loop session (docs/deploy.md): the
// simulator's plant in real time over UDP on loopback, against a controller
// in another process.

#include "deploy/hil_plant.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <stdexcept>

#include "core/closed_loop.h"
#include "core/dynamics.h"
#include "core/plant_engine.h"
#include "core/simulator.h"
#include "core/stop.h"
#include "core/trajectory.h"

namespace asmc::deploy {
namespace {

constexpr std::uint32_t kHello = 0x4c48534d, kState = 0x5453534d, kTorque = 0x5154534d, kStop = 0x5053534d;
constexpr std::size_t kStateBytes = 112, kTorqueBytes = 32;
constexpr std::uint32_t kProtocolVersion = 1;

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

}  // namespace

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

PlantSession RunPlantSession(int fd, const Scenario& sc, double rate, double duration,
                             const sockaddr_in& peer, const std::function<void(long)>& progress,
                             const std::atomic<bool>* stop_request) {
  PlantSession out;
  sockaddr_in to = peer;
  sockaddr_in* client = &to;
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
  double x[kStateSize] = {sc.initial.x, sc.initial.y,        sc.initial.phi,     0.0,
                          0.0,          sc.initial.omega[0], sc.initial.omega[1]};
  // Another engine (plant.engine: mujoco) steps its own model each period;
  // the reduced one is RK4 here, as in the simulator.
  std::unique_ptr<PlantStepper> engine;
  if (sc.contact.engine != PlantEngine::kReduced) {
    engine = PlantEngineOf(sc.contact.engine).stepper(sc, ts);
    engine->Read(x);
  }
  bool loaded = false;
  // The link's faults (faults.*), drawn from their own stream so that the
  // sensor noise is the same with and without them.
  const FaultOptions& faults = sc.faults;
  std::mt19937_64 fault_rng(sc.simulation.noise.seed ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto happens = [&](double p) { return p > 0.0 && unit(fault_rng) < p; };
  auto within = [](double t, double from, double length) { return length > 0.0 && t >= from && t < from + length; };
  double last_meas[5] = {0.0, 0.0, 0.0, 0.0, 0.0}, last_cmd[2] = {0.0, 0.0}, stuck_angle = 0.0;
  bool sent_any = false, stuck = false;
  double last_fresh = 0.0;  // the time of the last command in time
  std::mt19937_64 rng(sc.simulation.noise.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const NoiseOptions& noise = sc.simulation.noise;
  double applied[2] = {0.0, 0.0};
  const int substeps = std::max(1, sc.simulation.substeps);
  unsigned char buf[256];
  const std::int64_t period_ns = std::llround(ts * 1e9);
  const std::int64_t start = NowNs() + 2 * period_ns;
  for (long k = 0; k < steps; ++k) {
    if (stop_request != nullptr && stop_request->load(std::memory_order_relaxed)) {
      out.stopped = true;
      out.steps = k;
      break;
    }
    if (k % 64 == 0 && progress) progress(k);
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
    const double sd[5] = {noise.position, noise.position, noise.heading, noise.wheel_speed,
                          noise.wheel_speed};
    const int channel[5] = {kX, kY, kPhi, kOmega1, kOmega2};
    for (int j = 0; j < 5; ++j)
      if (sd[j] > 0.0) read[channel[j]] += sd[j] * gauss(rng);
    // The encoders count the plant's true wheel angles (wheel 1's stops
    // while its encoder is stuck).
    carried.n = static_cast<double>(k);
    for (int j = 0; j < kStateSize; ++j) carried.x[j] = x[j];
    const bool stick = within(t, faults.stick_at, faults.stick_for);
    if (stick && !stuck) stuck_angle = x[kTheta1];
    stuck = stick;
    if (stick) {
      carried.x[kTheta1] = stuck_angle;
      ++out.faults.stuck;
    }
    if (side.encoder) ReadEncoders(side, timing, carried, read);
    if (stick && !side.encoder) read[kOmega1] = 0.0;
    double meas[5];
    for (int j = 0; j < 5; ++j) meas[j] = read[channel[j]];
    // A frozen or stale measurement is the one sent before.
    if (sent_any && within(t, faults.freeze_at, faults.freeze_for)) {
      for (int j = 0; j < 5; ++j) meas[j] = last_meas[j];
      ++out.faults.frozen;
    } else if (sent_any && happens(faults.stale)) {
      for (int j = 0; j < 5; ++j) meas[j] = last_meas[j];
      ++out.faults.stale;
    }
    for (int j = 0; j < 5; ++j) last_meas[j] = meas[j];
    sent_any = true;
    // The link's delay: the state leaves late by the jitter drawn.
    if (faults.jitter > 0.0) {
      const double u = unit(fault_rng);
      double delay = faults.jitter_distribution == JitterDistribution::kUniform ? u * faults.jitter
                                                                               : -faults.jitter * std::log1p(-u);
      delay = std::min(delay, ts);
      SleepUntil(NowNs() + std::llround(delay * 1e9));
      ++out.faults.jittered;
      out.faults.jitter_sum_us += delay * 1e6;
      out.faults.jitter_max_us = std::max(out.faults.jitter_max_us, delay * 1e6);
    }
    const bool drop_state = happens(faults.loss);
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
    if (drop_state)
      ++out.faults.states_dropped;
    else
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
      if (faults.controller_stop > 0.0 && t >= faults.controller_stop) {
        ++out.faults.torques_after_stop;
        continue;
      }
      if (happens(faults.loss)) {
        ++out.faults.torques_dropped;
        continue;
      }
      out.rtt_us.push_back(static_cast<double>(arrived - sent_ns) * 1e-3);
      tau[0] = rtau[0];
      tau[1] = rtau[1];
      got = true;
      ++out.on_time;
    }
    if (got) {
      last_cmd[0] = tau[0], last_cmd[1] = tau[1];
      last_fresh = t;
    } else {
      ++out.held;
      // Without a command in time the drive holds the last torque, or
      // applies zero, or lets it decay; after the timeout, zero.
      if (faults.timeout > 0.0 && t - last_fresh >= faults.timeout) {
        tau[0] = tau[1] = 0.0;
        ++out.faults.timed_out;
      } else if (faults.on_miss == MissRule::kZero) {
        tau[0] = tau[1] = 0.0;
        ++out.faults.zeroed;
      } else if (faults.on_miss == MissRule::kDecay) {
        const double f = std::exp(-ts / faults.decay_time);
        for (int i = 0; i < 2; ++i) tau[i] = last_cmd[i] = last_cmd[i] * f;
        ++out.faults.decayed;
      }
    }
    // The delay, the limit, the rate limit and the lag apply as in the
    // simulator.
    DriveTorque(side, timing, tau, carried, applied);
    for (int i = 0; i < 2; ++i) out.torque_sq += applied[i] * applied[i];
    if (engine) {
      if (!loaded && t >= timing.load_time) {
        engine->ScaleLoad(1.0 + sc.simulation.events.load_fraction);
        loaded = true;
      }
      engine->Advance(applied, t >= timing.terrain_time ? after : plant);
      engine->Read(x);
      continue;
    }
    const WheelModel<double> now = side.events ? PlantAt(plant, after, timing, t) : plant;
    for (int j = 0; j < substeps; ++j) Rk4Step(now, x, applied, ts / substeps);
  }
  out.final_speed[0] = x[kOmega1], out.final_speed[1] = x[kOmega2];
  // Stragglers after the end count as late.
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 20) <= 0) break;
    if (recv(fd, buf, sizeof buf, 0) == static_cast<ssize_t>(kTorqueBytes)) ++out.late;
  }
  std::uint32_t stop[2] = {kStop, 0};
  for (int k = 0; k < 3; ++k)
    sendto(fd, stop, sizeof stop, 0, reinterpret_cast<sockaddr*>(client), sizeof *client);
  return out;
}

void CheckFaults(const FaultOptions& faults, double rate) {
  if (faults.jitter >= 1.0 / rate)
    throw std::invalid_argument("faults.jitter: must be below the control period (" + std::to_string(1.0 / rate) +
                                " s at --rate " + std::to_string(rate) + " Hz; got " + std::to_string(faults.jitter) +
                                " s)");
}

int BindLoopback(int port, int* bound) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw std::invalid_argument(std::string("cannot open a UDP socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const std::string why = std::strerror(errno);
    close(fd);
    throw std::invalid_argument("cannot bind 127.0.0.1:" + std::to_string(port) + " (" + why + ")");
  }
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  *bound = ntohs(a.sin_port);
  return fd;
}

void AwaitHello(int fd, double seconds, sockaddr_in* client) {
  const std::int64_t until = NowNs() + static_cast<std::int64_t>(seconds * 1e9);
  unsigned char buf[64];
  for (;;) {
    const std::int64_t left = until - NowNs();
    pollfd p{fd, POLLIN, 0};
    if (left <= 0 || poll(&p, 1, static_cast<int>(left / 1000000) + 1) <= 0)
      throw std::invalid_argument("no controller said hello within " +
                                  std::to_string(static_cast<int>(seconds)) +
                                  " s (docs/deploy.md gives the wire format)");
    socklen_t len = sizeof *client;
    const ssize_t n = recvfrom(fd, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(client), &len);
    std::uint32_t magic = 0, version = 0;
    if (n == 8) {
      std::memcpy(&magic, buf, 4);
      std::memcpy(&version, buf + 4, 4);
    }
    if (magic != kHello) continue;  // not a hello: not for us
    if (version != kProtocolVersion)
      throw std::invalid_argument("a controller said hello in protocol version " + std::to_string(version) +
                                  "; this plant server speaks version " + std::to_string(kProtocolVersion) +
                                  " (docs/deploy.md gives the wire format)");
    return;
  }
}

}  // namespace asmc::deploy
