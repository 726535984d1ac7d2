#pragma once
/// Sampled-data closed-loop simulation (docs/equations.md section 4): every Ts the
/// controller reads the (optionally noisy) state, its torque is held
/// (zero-order hold, optionally one sample late, optionally saturated) while
/// the plant is integrated by RK4 with a whole number of substeps.

#include "core/problem.h"
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/controller.h"
#include "core/dynamics.h"
#include "core/metrics.h"
#include "core/platform.h"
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

/// Wheel encoders (docs/model.md, "Encoders"): the controller reads each
/// wheel's angle as a whole number of ticks, and its speed as the backward
/// difference of those angles over Ts, low-pass filtered.
struct EncoderOptions {
  int ticks = 0;           ///< ticks per wheel revolution; 0 reads the speed from an ideal sensor
  double bandwidth = 0.0;  ///< first-order filter of the difference [Hz]; 0 = no filter
  bool Enabled() const { return ticks > 0; }
};

/// The drive between the controller and the wheel (docs/model.md,
/// "Actuator"): a torque rate limit, then a first-order lag.
struct ActuatorOptions {
  double lag = 0.0;                                             ///< time constant [s]; 0 = ideal
  double rate_limit = std::numeric_limits<double>::infinity();  ///< |dtau/dt| [N m/s]
};

/// What changes during a run (docs/model.md, "Events"): from load_time on,
/// the cart's mass and inertia are (1 + load_fraction) times their values;
/// from terrain_time on, both wheels' Coulomb friction F_s grows by
/// terrain_coulomb and their viscous friction F_v by terrain_viscous. An
/// infinite time is no event.
struct PlantEvents {
  double load_time = std::numeric_limits<double>::infinity();  ///< [s]
  double load_fraction = 0.0;                                  ///< [-], > -1
  double terrain_time = std::numeric_limits<double>::infinity();  ///< [s]
  double terrain_coulomb = 0.0;                                   ///< [N m]
  double terrain_viscous = 0.0;                                   ///< [N m s]
  bool Any() const { return load_time < std::numeric_limits<double>::infinity() ||
                            terrain_time < std::numeric_limits<double>::infinity(); }
  Problem Validate() const;
};

/// The plant after a run's events (mass, inertia and friction changed).
PlatformParams AfterEvents(const PlatformParams& p, const PlantEvents& events);

/// The longest delay a run may have, in control periods.
inline constexpr int kMaxDelay = 32;

/// Where the controller's pose comes from (SimOptions::pose).
enum class PoseSource { kTruth, kOdometry };
inline constexpr std::array<Named<PoseSource>, 2> kPoseSourceNames = {
    {{"truth", PoseSource::kTruth}, {"odometry", PoseSource::kOdometry}}};

struct SimOptions {
  double duration = 30.0;                                         ///< [s]
  double control_period = 1e-3;                                   ///< Ts [s]
  int substeps = 1;                                               ///< RK4 steps per control period
  double torque_limit = std::numeric_limits<double>::infinity();  ///< |tau_i| limit [N m]
  int delay = 0;  ///< the torque computed at n Ts is applied at (n + delay) Ts, 0..kMaxDelay
  NoiseOptions noise;
  EncoderOptions encoder;
  ActuatorOptions actuator;
  PlantEvents events;
  /// Where the controller's pose (x, y, phi) comes from: the plant's true
  /// pose (with its noise), or dead reckoning from the wheel angles it
  /// reads (the encoders' counts when encoders are on), with the nominal
  /// model's r and b: slip then becomes a pose error it cannot see.
  PoseSource pose = PoseSource::kTruth;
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
/// With events in the options, `after` is the plant after them
/// (MakeWheelModel(AfterEvents(...))); without, it is ignored.
/// `progress`, when given, is called every kProgressSteps steps with the
/// steps done and in all (a progress line; it may throw to stop the run).
using ProgressHook = std::function<void(long done, long total)>;
inline constexpr long kProgressSteps = 16384;
struct ContactRow;  // core/plant_engine.h
RunResult Simulate(const WheelModel<double>& plant, const Controller& controller,
                   const Trajectory& trajectory, const SimOptions& options, const MetricsOptions& metrics,
                   const InitialState& initial, std::vector<LogRow>* log = nullptr,
                   const WheelModel<double>* after = nullptr, const ProgressHook* progress = nullptr,
                   std::vector<ContactRow>* contact_log = nullptr);

/// One RK4 step of length h with constant torque (exposed for tests and benchmarks).
void Rk4Step(const WheelModel<double>& plant, double x[kStateSize], const double tau[2], double h);

}  // namespace asmc
