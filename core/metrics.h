#pragma once
/// Per-run performance metrics, accumulated online so that a run needs no
/// log. Definitions and units: docs/metrics.md.

#include <string>

namespace asmc {

struct MetricsOptions {
  double convergence_tolerance = 0.01;  ///< |e| tolerance for the convergence time [m]
  double reaching_tolerance = 0.05;     ///< max_i |s_i| tolerance for the reaching time [m/s]
  std::string Validate() const;
};

struct RunMetrics {
  double duration = 0.0;               ///< simulated time actually run [s]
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
  double chattering = 0.0;             ///< total variation of tau (both wheels) per second [N m/s]
  bool has_gain_bounds = false;        ///< the controller adapts gains between bounds
  double gain_at_min[2] = {0.0, 0.0};  ///< fraction of control steps with k_i = K_min,i
  double gain_at_max[2] = {0.0, 0.0};  ///< fraction of control steps with k_i = K_max,i
  double k_lowest[2] = {0.0, 0.0};     ///< smallest k_i used [m/s^2]
  double k_highest[2] = {0.0, 0.0};    ///< largest k_i used [m/s^2]
  bool diverged = false;
  std::string divergence_reason;  ///< empty unless diverged
  long steps = 0;                 ///< control steps simulated
  long requested_steps = 0;       ///< control steps the run was asked for
};

/// Streaming metric sums of one run (V = double) or of N lanes.
template <typename V>
struct MetricsState {
  V ise{0.0}, iae{0.0}, max_error{0.0}, tail_sq{0.0}, tail_n{0.0}, tail_max{0.0};
  V convergence_time{0.0}, converged{0.0}, reached{0.0}, reaching_time{0.0};
  V sum_tau_sq{0.0}, effort{0.0}, torque_peak{0.0}, chattering{0.0};
  V last_tau[2] = {V(0.0), V(0.0)};
  V at_min[2] = {V(0.0), V(0.0)}, at_max[2] = {V(0.0), V(0.0)};
  V k_lowest[2] = {V(0.0), V(0.0)}, k_highest[2] = {V(0.0), V(0.0)};
  V steps{0.0};
};

/// The fixed parameters of the accumulation.
struct MetricsSetup {
  double ts = 1e-3, tail_start = 0.0, convergence_tolerance = 0.01, reaching_tolerance = 0.05;
  double k_min[2] = {0, 0}, k_max[2] = {0, 0};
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
  MetricsState<double> state_;
  long requested_steps_ = 0;
  bool has_gain_bounds_ = false;
};

}  // namespace asmc
