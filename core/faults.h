#pragma once
/// Faults of a real-time link (keys faults.*, docs/deploy.md "Faults in the
/// loop"): what asmc plant-server and asmc hil inject between the plant and
/// the controller, and what the drive does when a command misses its
/// deadline. All off by default; the offline simulation has none.

#include <array>
#include <string>

#include "core/named.h"
#include "core/problem.h"

namespace asmc {

/// What the drive applies in a period whose command did not come in time.
enum class MissRule { kHold, kZero, kDecay };
inline constexpr std::array<Named<MissRule>, 3> kMissRuleNames = {
    {{"hold", MissRule::kHold}, {"zero", MissRule::kZero}, {"decay", MissRule::kDecay}}};

enum class JitterDistribution { kUniform, kExponential };
inline constexpr std::array<Named<JitterDistribution>, 2> kJitterNames = {
    {{"uniform", JitterDistribution::kUniform}, {"exponential", JitterDistribution::kExponential}}};

struct FaultOptions {
  double loss = 0.0;    ///< probability that a datagram (a state or a torque) is lost [0, 1]
  double jitter = 0.0;  ///< the state's send delay: uniform on [0, jitter] or exponential of mean jitter [s]
  JitterDistribution jitter_distribution = JitterDistribution::kUniform;
  double stale = 0.0;        ///< probability that a state repeats the last one sent (a stale reading) [0, 1]
  double freeze_at = 0.0;    ///< from this time [s] ...
  double freeze_for = 0.0;   ///< ... this long the measurement sent stays the one before (0: never) [s]
  double stick_at = 0.0;     ///< from this time [s] ...
  double stick_for = 0.0;    ///< ... this long wheel 1's encoder count stops (0: never) [s]
  double controller_stop = 0.0;  ///< from this time on the controller's torques are lost (0: never) [s]
  MissRule on_miss = MissRule::kHold;
  double decay_time = 0.05;  ///< on_miss decay: the torque's time constant [s]
  double timeout = 0.0;      ///< without a command for this long, the drive applies zero (0: never) [s]

  bool Any() const {
    return loss > 0.0 || jitter > 0.0 || stale > 0.0 || freeze_for > 0.0 || stick_for > 0.0 ||
           controller_stop > 0.0 || on_miss != MissRule::kHold || timeout > 0.0;
  }
  Problem Validate() const;
};

}  // namespace asmc
