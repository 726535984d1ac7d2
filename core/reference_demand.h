#pragma once
/// What a reference asks of a platform's wheels, and the time scale that
/// brings it within a robot's limits: the wheel speeds and torques of exact
/// tracking of y_d(t) by the look-ahead point (no initial error, no
/// feedback), from the inverse of the model the simulator integrates.

#include <string>
#include <vector>

#include "core/scenario.h"

namespace asmc {

/// A robot's actuator limits per wheel; 0 = not known.
struct RobotLimits {
  double torque = 0.0;  ///< |tau_i| [N m]
  double speed = 0.0;   ///< |omega_i| [rad/s]
};

/// Exact tracking of the scenario's reference over its duration at `samples`
/// instants, from its initial heading: wheel speeds (omega = J^-1 y_d_dot,
/// the heading integrated from it) and the torques of the plant `p` that
/// give them (tau = H (omega_dot - omega_dot at tau = 0)).
struct ReferenceDemand {
  std::vector<double> t;
  std::vector<double> omega[2];  ///< [rad/s]
  std::vector<double> tau[2];    ///< [N m]
  double PeakSpeed(int wheel) const;
  double PeakTorque(int wheel) const;
};

/// Throws std::invalid_argument when the reference is singular for the
/// look-ahead point (d = 0) or the scenario is invalid.
ReferenceDemand DemandOf(const Scenario& scenario, const PlatformParams& p, int samples = 4000);

/// The factor s that stretches the scenario's time (reference and duration)
/// so that exact tracking by `p` asks at most `fraction` of the speed limit
/// of each wheel and at most the Coulomb floor (F_s + |offset| + F_turn)
/// plus `fraction` of what the torque limit leaves above it: the smallest
/// such s, and at least 1 (a robot that could go faster follows the
/// reference at its own pace). 1 when neither limit is known. Throws std::invalid_argument, naming the wheel, when the
/// Coulomb floor alone reaches the torque limit.
double TimeScaleFor(const Scenario& scenario, const PlatformParams& p, const RobotLimits& limits,
                    double fraction = 0.5);

/// Stretches the scenario's time by s: the reference's period and start
/// time (or its waypoint times), and the simulated duration.
void ScaleTime(Scenario& scenario, double s);

}  // namespace asmc
