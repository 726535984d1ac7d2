#pragma once
/// The plant side of hardware in the loop (docs/deploy.md gives the wire
/// format): the simulator's plant, sensors and drive run in real time and
/// exchange UDP datagrams on 127.0.0.1 with a controller in another process,
/// such as examples/hil/asmc_hil_client.c built against the exported header.
/// The errors a user can meet (a port taken, no controller) are
/// std::invalid_argument with one line.

#include <netinet/in.h>

#include <atomic>
#include <functional>
#include <vector>

#include "core/scenario.h"

namespace asmc::deploy {

/// What one session counted.
struct PlantSession {
  long sent = 0, on_time = 0, late = 0, bad = 0, held = 0, wake_misses = 0;
  /// The injected faults' counts (faults.*): datagrams dropped each way,
  /// torques lost after the controller stopped, steps whose state was stale,
  /// frozen or read a stuck encoder, steps at zero torque after the timeout,
  /// and the states' send delay.
  struct Faults {
    long states_dropped = 0, torques_dropped = 0, torques_after_stop = 0, stale = 0, frozen = 0, stuck = 0;
    long zeroed = 0, decayed = 0, timed_out = 0, jittered = 0;
    double jitter_sum_us = 0.0, jitter_max_us = 0.0;
  } faults;
  double final_speed[2] = {0.0, 0.0};  ///< the wheels' speeds at the end [rad/s]
  std::vector<double> rtt_us, wake_us;  ///< round trips and wake-up lateness [us]
  double tail_sq = 0.0, max_error = 0.0, torque_sq = 0.0;
  long tail_n = 0, steps = 0;
  bool diverged = false;
  bool stopped = false;  ///< a stop request (core/stop.h) ended it early
};

/// A UDP socket bound to 127.0.0.1:`port` (0: any free port); the port in `bound`.
int BindLoopback(int port, int* bound);

/// Waits up to `seconds` for a controller's hello on `fd`; its address in `client`.
void AwaitHello(int fd, double seconds, sockaddr_in* client);

/// One session of `duration` seconds at `rate` Hz: every control period it
/// sends the state the scenario's sensors read and applies the torque that
/// came back before the next period, else holds the last one; the drive's
/// delay, limit, rate limit and lag and the scenario's events apply as in
/// the simulator. `progress` (may be empty) gets the steps done. Once
/// `stop_request` (may be null) is set, the session ends early (`stopped`). It sends
/// the stop datagram at the end.
PlantSession RunPlantSession(int fd, const Scenario& sc, double rate, double duration,
                             const sockaddr_in& client, const std::function<void(long)>& progress,
                             const std::atomic<bool>* stop_request = nullptr);

/// Throws std::invalid_argument (one line) when the faults do not fit a
/// session at `rate` Hz: a jitter of a period or more.
void CheckFaults(const FaultOptions& faults, double rate);

/// The `q` quantile of `v` by linear interpolation (NaN when empty).
double Percentile(std::vector<double> v, double q);

}  // namespace asmc::deploy
