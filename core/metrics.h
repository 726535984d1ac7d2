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

/// Streaming accumulator: Add() once per control step, Finish() at the end.
class MetricsAccumulator {
 public:
  MetricsAccumulator(const MetricsOptions& options, double control_period, double requested_duration,
                     bool has_gain_bounds, const double k_min[2], const double k_max[2]);
  void Add(double t, const double e[2], const double s[2], const double tau[2], const double k[2]);
  /// A diverged run reports tail and maximum errors of at least
  /// `divergence_error` (the error that ended it, or the bound).
  RunMetrics Finish(bool diverged, const std::string& reason, double divergence_error = 0.0) const;

 private:
  MetricsOptions opt_;
  double ts_;
  double tail_start_;
  long requested_steps_;
  double k_min_[2], k_max_[2];
  RunMetrics m_;
  double tail_sq_ = 0.0;
  long tail_n_ = 0;
  double last_tau_[2] = {0.0, 0.0};
  long at_min_[2] = {0, 0}, at_max_[2] = {0, 0};
  double sum_tau_sq_ = 0.0;
  double last_t_ = 0.0;
};

}  // namespace asmc
