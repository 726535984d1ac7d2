#pragma once
/// Per-run performance metrics, accumulated online so that a run needs no
/// log. Definitions and units: docs/metrics.md.

#include "core/problem.h"
#include <string>

namespace asmc {

struct MetricsOptions {
  double convergence_tolerance = 0.01;  ///< |e| tolerance for the convergence time [m]
  double reaching_tolerance = 0.05;     ///< max_i |s_i| tolerance for the reaching time [m/s]
  Problem Validate() const;
};

struct RunMetrics {
  double duration = 0.0;               ///< simulated time actually run [s]
  double control_period = 0.0;         ///< Ts of the run [s]
  double tail_rms_error = 0.0;         ///< RMS of |e| over the last third of the requested run [m]
  double tail_max_error = 0.0;         ///< max of |e| over the last third [m]
  double max_error = 0.0;              ///< max of |e| over the whole run [m]
  double ise = 0.0;                    ///< integral of |e|^2 [m^2 s]
  double iae = 0.0;                    ///< integral of |e| [m s]
  double convergence_time = 0.0;       ///< last time |e| > tolerance (0 if never) [s]
  bool converged = false;              ///< |e| <= tolerance at the end of the run
  double reaching_time = 0.0;          ///< first time max_i |s_i| <= reaching tolerance [s]
  bool reached = false;                ///< s entered the reaching layer at all
  double effort = 0.0;                 ///< integral of |tau|^2 [N^2 m^2 s]
  double torque_rms = 0.0;             ///< RMS over time and both wheels of tau_i [N m]
  double torque_peak = 0.0;            ///< max over time and wheels of |tau_i| [N m]
  double torque_peak_time = 0.0;       ///< first time the peak torque was applied [s]
  double chattering = 0.0;             ///< total variation of tau (both wheels) per second [N m/s]
  bool has_gain_bounds = false;        ///< the controller adapts gains between bounds
  double gain_at_min[2] = {0.0, 0.0};  ///< fraction of control steps with k_i = K_min,i
  double gain_at_max[2] = {0.0, 0.0};  ///< fraction of control steps with k_i = K_max,i
  double k_lowest[2] = {0.0, 0.0};     ///< smallest k_i used [m/s^2]
  double k_highest[2] = {0.0, 0.0};    ///< largest k_i used [m/s^2]
  /// Rise of the gain over the tail window, per second, the larger channel:
  /// (k_i at the end - k_i at the tail start) / tail length [m/s^2 per s].
  /// Positive means the gain is still climbing (windup, docs/metrics.md).
  double gain_growth = 0.0;
  /// |k_i at the end - k_i at the tail start| / tail length, the larger
  /// channel: a gain still moving either way at the end, so that the run
  /// does not show where it settles [m/s^2 per s].
  double gain_drift = 0.0;
  /// The rate at which a rising gain closes its headroom: max_i of
  /// max(0, rise_i) / (K_max,i - k_i at the end, at least 1 % of
  /// K_max,i - K_min,i), the inverse of the time it
  /// would take to reach K_max if the tail's trend went on [1/s]. Below
  /// 1 / T_long, no channel reaches K_max within T_long.
  double windup_rate = 0.0;
  /// Discrete-time slope of the boundary layer, k_top Ts rho / w, the larger
  /// channel (k_top: K_max, or k of the fixed-gain law; rho: the largest
  /// eigenvalue of H^-1 H0, the nominal over the true inertia). Inside the
  /// layer s_{n+1} = (1 - slope) s_n: stable below 2, below 1 with a
  /// one-sample delay (docs/tuning.md). Infinite for sign switching [-].
  double layer_slope = 0.0;
  double torque_peak_wheel[2] = {0.0, 0.0};  ///< max over time of |tau_i|, per wheel [N m]
  /// The largest share of the traction its contact can carry that a wheel
  /// was commanded, max over time and wheels of |tau_i| / (r mu_i N_i): mu_i
  /// the tyre's friction, N_i its normal load (on the reduced engine the
  /// static load split, StaticTractionShare; on MuJoCo the contact force of
  /// each step). Above 1 the tyre slips [-].
  double traction_peak = 0.0;
  /// The largest distance between the pose the controller read from its
  /// odometry and the true pose, at P0 (0 when the pose is the truth) [m].
  double odometry_drift = 0.0;
  bool diverged = false;
  std::string divergence_reason;  ///< empty unless diverged
  long steps = 0;                 ///< control steps simulated
  long requested_steps = 0;       ///< control steps the run was asked for
};

/// The streaming sums of one run, as one list of fields (X(name)): the
/// scalar fields, then the per-channel pairs. The struct, the lane reset and
/// the lane unpack are all generated from these two lists.
#define ASMC_METRIC_SUMS(X)                                                                                  \
  X(ise) X(iae) X(max_error) X(tail_sq) X(tail_n) X(tail_max) X(convergence_time) X(converged) X(reached) \
      X(reaching_time) X(sum_tau_sq) X(effort) X(torque_peak) X(torque_peak_time) X(chattering) X(steps)       \
          X(odometry_drift)
#define ASMC_METRIC_PAIRS(X) \
  X(last_tau) X(at_min) X(at_max) X(k_lowest) X(k_highest) X(k_tail) X(k_last) X(tau_peak)

/// Streaming metric sums of one run (V = double) or of N lanes.
template <typename V>
struct MetricsState {
#define ASMC_DECLARE_SUM(f) V f{0.0};
#define ASMC_DECLARE_PAIR(f) V f[2] = {V(0.0), V(0.0)};
  ASMC_METRIC_SUMS(ASMC_DECLARE_SUM)
  ASMC_METRIC_PAIRS(ASMC_DECLARE_PAIR)
#undef ASMC_DECLARE_SUM
#undef ASMC_DECLARE_PAIR
};

/// Calls f(a.field, b.field) for every field of two metric states, in the
/// order of the field lists (for lane packing and unpacking).
template <typename A, typename B, typename F>
inline void ForEachMetricField(A& a, B& b, F&& f) {
#define ASMC_VISIT_SUM(x) f(a.x, b.x);
#define ASMC_VISIT_PAIR(x) f(a.x[0], b.x[0]), f(a.x[1], b.x[1]);
  ASMC_METRIC_SUMS(ASMC_VISIT_SUM)
  ASMC_METRIC_PAIRS(ASMC_VISIT_PAIR)
#undef ASMC_VISIT_SUM
#undef ASMC_VISIT_PAIR
}

/// The fixed parameters of the accumulation shared by every lane.
struct MetricsSetup {
  double convergence_tolerance = 0.01, reaching_tolerance = 0.05;
  double k_min[2] = {0, 0}, k_max[2] = {0, 0};
  bool has_gain_bounds = false;
  static MetricsSetup Make(const MetricsOptions& options, bool has_gain_bounds, const double k_min[2],
                           const double k_max[2]);
};

/// The time base of one run (one value per lane for lanes): control period
/// and the start of the tail window (the last third of the requested run).
template <typename V>
struct MetricsClock {
  V ts{1e-3};
  V tail_start{0.0};
};

/// Streaming accumulator: Add() once per control step, Finish() at the end.
/// The arithmetic is AddMetrics/FinishMetrics of core/step_math.h, shared
/// with the lock-step batch.
class MetricsAccumulator {
 public:
  MetricsAccumulator(const MetricsOptions& options, double control_period, double requested_duration,
                     bool has_gain_bounds, const double k_min[2], const double k_max[2]);
  void Add(double t, const double e[2], const double s[2], const double tau[2], const double k[2]);
  /// A diverged run reports tail and maximum errors of at least
  /// `divergence_error` (the error that ended it, or the bound).
  RunMetrics Finish(bool diverged, const std::string& reason, double divergence_error = 0.0) const;

 private:
  MetricsSetup setup_;
  MetricsClock<double> clock_;
  MetricsState<double> state_;
  long requested_steps_ = 0;
};

}  // namespace asmc
