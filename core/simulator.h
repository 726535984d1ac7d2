#pragma once
/// Sampled-data closed-loop simulation (docs/equations.md section 4): every Ts the
/// controller reads the (optionally noisy) state, its torque is held
/// (zero-order hold, optionally one sample late, optionally saturated) while
/// the plant is integrated by RK4 with a whole number of substeps.

#include "core/problem.h"
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/controller.h"
#include "core/dynamics.h"
#include "core/metrics.h"
#include "core/trajectory.h"

namespace asmc {

/// Seeded Gaussian measurement noise (standard deviations); 0 disables a channel.
struct NoiseOptions {
  std::uint64_t seed = 1;
  double position = 0.0;     ///< on x and y [m]
  double heading = 0.0;      ///< on phi [rad]
  double wheel_angle = 0.0;  ///< on theta_i [rad]
  double wheel_speed = 0.0;  ///< on omega_i [rad/s]
  bool Enabled() const { return position > 0 || heading > 0 || wheel_angle > 0 || wheel_speed > 0; }
};

struct SimOptions {
  double duration = 30.0;                                         ///< [s]
  double control_period = 1e-3;                                   ///< Ts [s]
  int substeps = 1;                                               ///< RK4 steps per control period
  double torque_limit = std::numeric_limits<double>::infinity();  ///< |tau_i| limit [N m]
  bool delay = false;                                             ///< apply the torque one sample late
  NoiseOptions noise;
  double divergence_bound = 10.0;  ///< |e| above this ends the run as diverged [m]
  double speed_bound = 1.0e4;      ///< |omega_i| above this ends the run as diverged [rad/s]

  /// Number of control steps, round(duration / Ts).
  long Steps() const;
  /// Empty when valid, else "key: what is allowed (got value)".
  Problem Validate() const;
};

/// Initial plant state. The wheel angles start at 0.
struct InitialState {
  double x = 0.0, y = 0.0, phi = 0.0;
  double omega[2] = {0.0, 0.0};
  Problem Validate() const;
};

/// One row of the run log, in the column order of kLogHeader.
using LogRow = std::array<double, 18>;
inline constexpr const char* kLogHeader =
    "t,x,y,phi,theta1,theta2,omega1,omega2,tau1,tau2,yd1,yd2,e1,e2,s1,s2,k1,k2";

struct RunResult {
  RunMetrics metrics;
  double final_state[kStateSize];
};

/// Runs one closed loop. With a log, it is filled with one row per control
/// step (reserved before the loop, so the loop itself allocates nothing).
/// A run that diverges ends early with metrics.diverged set; it never throws
/// for numerical reasons. Throws std::invalid_argument on invalid options.
RunResult Simulate(const WheelModel<double>& plant, const Controller& controller,
                   const Trajectory& trajectory, const SimOptions& options, const MetricsOptions& metrics,
                   const InitialState& initial, std::vector<LogRow>* log = nullptr);

/// One RK4 step of length h with constant torque (exposed for tests and benchmarks).
void Rk4Step(const WheelModel<double>& plant, double x[kStateSize], const double tau[2], double h);

}  // namespace asmc
