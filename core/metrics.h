#pragma once
/// Per-run performance metrics, accumulated online so that a run needs no
/// log. Each member is one row of kMetricRows (below): its one name, unit
/// and definition; docs/metrics.md is the table the rows make.

#include "core/problem.h"
#include <iterator>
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
  double tail_rms = 0.0;               ///< RMS of |e| over the last third of the requested run [m]
  double tail_max = 0.0;               ///< max of |e| over the last third [m]
  double max_error = 0.0;              ///< max of |e| over the whole run [m]
  double ise = 0.0;                    ///< integral of |e|^2 [m^2 s]
  double iae = 0.0;                    ///< integral of |e| [m s]
  double convergence = 0.0;            ///< last time |e| > tolerance (0 if never) [s]
  bool converged = false;              ///< |e| <= tolerance at the end of the run
  double reaching = 0.0;               ///< first time max_i |s_i| <= reaching tolerance [s]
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

/// One member of RunMetrics, declared once. Its name is the metric's only
/// name: the key of the run document (MetricsToJson), the metric an
/// objective, a limit or a failure criterion names (those `scored`), the
/// column of validation and stress documents and Python's key. The wire
/// (core/wire.cc), the run document, tuning's table (tuning/objective.h)
/// and docs/metrics.md's table (`asmc scenarios --metrics`) are all made
/// from these rows: a new metric is its member and its row.
struct MetricRow {
  enum class Kind { kNumber, kPair, kFlag, kCount, kText };
  const char* name = "";
  const char* unit = "-";
  Kind kind = Kind::kNumber;
  double RunMetrics::* number = nullptr;       ///< kNumber
  double (RunMetrics::* pair)[2] = nullptr;    ///< kPair: per wheel (channel)
  bool RunMetrics::* flag = nullptr;           ///< kFlag
  long RunMetrics::* count = nullptr;          ///< kCount
  std::string RunMetrics::* text = nullptr;    ///< kText (left out of the run document when empty)
  const char* meaning = "";     ///< one line, for messages and help
  const char* definition = "";  ///< docs/metrics.md's definition ("" : the meaning)
  bool scored = false;          ///< an objective, a limit or a criterion may name it
  double default_weight = 0.0;  ///< its weight in the default objective (scored only)
  bool gain_bounds = false;     ///< null in the run document for a law without gain bounds

  /// The row as a scored metric, with its weight in the default objective.
  constexpr MetricRow Scored(double weight = 0.0) const {
    MetricRow r = *this;
    r.scored = true, r.default_weight = weight;
    return r;
  }
  constexpr MetricRow Defined(const char* text_of_docs) const {
    MetricRow r = *this;
    r.definition = text_of_docs;
    return r;
  }
  /// A scored value: the number, the larger channel of a pair, 1 for a true
  /// flag, the count.
  double Value(const RunMetrics& m) const {
    switch (kind) {
      case Kind::kNumber: return m.*number;
      case Kind::kPair: return (m.*pair)[0] > (m.*pair)[1] ? (m.*pair)[0] : (m.*pair)[1];
      case Kind::kFlag: return m.*flag ? 1.0 : 0.0;
      case Kind::kCount: return static_cast<double>(m.*count);
      case Kind::kText: break;
    }
    return 0.0;
  }
};

namespace metric_rows {
constexpr MetricRow Number(const char* name, const char* unit, double RunMetrics::* m, const char* meaning) {
  MetricRow r;
  r.name = name, r.unit = unit, r.kind = MetricRow::Kind::kNumber, r.number = m, r.meaning = meaning;
  return r;
}
constexpr MetricRow Pair(const char* name, const char* unit, double (RunMetrics::* m)[2], const char* meaning,
                         bool gain_bounds = false) {
  MetricRow r;
  r.name = name, r.unit = unit, r.kind = MetricRow::Kind::kPair, r.pair = m, r.meaning = meaning;
  r.gain_bounds = gain_bounds;
  return r;
}
constexpr MetricRow Flag(const char* name, bool RunMetrics::* m, const char* meaning) {
  MetricRow r;
  r.name = name, r.kind = MetricRow::Kind::kFlag, r.flag = m, r.meaning = meaning;
  return r;
}
constexpr MetricRow Count(const char* name, long RunMetrics::* m, const char* meaning) {
  MetricRow r;
  r.name = name, r.kind = MetricRow::Kind::kCount, r.count = m, r.meaning = meaning;
  return r;
}
constexpr MetricRow Text(const char* name, std::string RunMetrics::* m, const char* meaning) {
  MetricRow r;
  r.name = name, r.kind = MetricRow::Kind::kText, r.text = m, r.meaning = meaning;
  return r;
}
}  // namespace metric_rows

/// Every member of RunMetrics, in the order of the wire. The scored rows,
/// in this order, are tuning's metrics (their index is the metric's).
inline constexpr MetricRow kMetricRows[] = {
    metric_rows::Number("duration", "s", &RunMetrics::duration, "simulated time actually run"),
    metric_rows::Number("control_period", "s", &RunMetrics::control_period,
                        "the run's Ts (a member's own when the ensemble draws it)"),
    metric_rows::Number("tail_rms", "m", &RunMetrics::tail_rms, "RMS tracking error over the last third")
        .Defined("RMS of `|e|` over the samples with `t >= 2T/3` (the last third of the requested run)")
        .Scored(1000.0),
    metric_rows::Number("tail_max", "m", &RunMetrics::tail_max, "largest tracking error over the last third")
        .Defined("max of `|e|` over the same samples")
        .Scored(),
    metric_rows::Number("max_error", "m", &RunMetrics::max_error, "largest tracking error over the whole run")
        .Defined("max of `|e|` over the whole run"),
    metric_rows::Number("ise", "m^2 s", &RunMetrics::ise, "integral of the squared error")
        .Defined("ISE, `sum |e|^2 Ts`")
        .Scored(10.0),
    metric_rows::Number("iae", "m s", &RunMetrics::iae, "integral of the error").Defined("IAE, `sum |e| Ts`").Scored(),
    metric_rows::Number("effort", "N^2 m^2 s", &RunMetrics::effort, "integral of |tau|^2")
        .Defined("control effort, `sum (tau1^2 + tau2^2) Ts`")
        .Scored(1e-5),
    metric_rows::Number("torque_rms", "N m", &RunMetrics::torque_rms, "RMS wheel torque")
        .Defined("`sqrt(mean over samples and both wheels of tau_i^2)`")
        .Scored(),
    metric_rows::Number("torque_peak", "N m", &RunMetrics::torque_peak, "largest wheel torque")
        .Defined("`max over samples and wheels of |tau_i|`")
        .Scored(),
    metric_rows::Number("torque_peak_time", "s", &RunMetrics::torque_peak_time,
                        "first time the peak torque was applied")
        .Defined("first sample time at which the peak torque was applied; a peak in the first samples is set by "
                 "the initial error, not by tracking"),
    metric_rows::Number("chattering", "N m/s", &RunMetrics::chattering, "total variation of the torque per second")
        .Defined("total variation of the torque per second: `sum_n (|tau1_n - tau1_{n-1}| + |tau2_n - "
                 "tau2_{n-1}|) / (N Ts)`")
        .Scored(1e-3),
    metric_rows::Number("convergence", "s", &RunMetrics::convergence, "last time the error was above the tolerance")
        .Defined("last time `|e|` exceeds the tolerance: `t_n + Ts` for the last sample with `|e| > tol`, 0 if none "
                 "(`metrics.convergence_tolerance`, default 0.01 m)")
        .Scored(0.1),
    metric_rows::Flag("converged", &RunMetrics::converged, "`|e| <= tol` at the last sample"),
    metric_rows::Number("reaching", "s", &RunMetrics::reaching, "first time s entered the reaching layer")
        .Defined("first sample time at which `max_i |s_i| <= metrics.reaching_tolerance` (default 0.05 m/s); the "
                 "run length if never")
        .Scored(),
    metric_rows::Flag("reached", &RunMetrics::reached, "`s` entered that layer at all"),
    metric_rows::Number("gain_growth", "m/s^2 per s", &RunMetrics::gain_growth,
                        "rise of the gain per second over the last third (windup)")
        .Defined("`max_i (k_i at the last sample - k_i at the first tail sample) / tail length`: positive when a "
                 "gain is still climbing at the end (windup); 0 for the fixed-gain SMC")
        .Scored(),
    metric_rows::Number("gain_drift", "m/s^2 per s", &RunMetrics::gain_drift,
                        "change of the gain per second over the last third, either way (not yet settled)")
        .Defined("the same with the absolute value: a gain still moving either way, so that the run does not show "
                 "where it settles")
        .Scored(),
    metric_rows::Number("windup_rate", "1/s", &RunMetrics::windup_rate,
                        "rise of the gain over its headroom to K_max: 1 / the time to reach K_max")
        .Defined("`max_i max(0, rise_i) / (K_max,i - k_i at the end)` (the headroom at least 1 % of `K_max,i - "
                 "K_min,i`), with `rise_i` the gain's rise per second over the tail: the inverse of the time a "
                 "rising gain would take to reach `K_max` if its trend went on; below `1 / T`, it does not reach "
                 "`K_max` within `T`")
        .Scored(),
    metric_rows::Flag("has_gain_bounds", &RunMetrics::has_gain_bounds, "the law adapts its gains between bounds"),
    metric_rows::Pair("gain_at_min", "-", &RunMetrics::gain_at_min, "share of control steps with k_i at K_min,i",
                      true)
        .Defined("per channel, the share of samples with `k_i <= K_min,i`; `null` for a law without gain bounds"),
    metric_rows::Pair("gain_at_max", "-", &RunMetrics::gain_at_max,
                      "share of control steps with k at K_max, the larger channel", true)
        .Defined("per channel, the share of samples with `k_i >= K_max,i` (scored: the larger channel); `null` for "
                 "a law without gain bounds")
        .Scored(),
    metric_rows::Pair("k_lowest", "m/s^2", &RunMetrics::k_lowest, "smallest k_i used"),
    metric_rows::Pair("k_highest", "m/s^2", &RunMetrics::k_highest, "largest k_i used"),
    metric_rows::Number("layer_slope", "-", &RunMetrics::layer_slope,
                        "discrete-time boundary-layer slope k Ts rho / w")
        .Defined("discrete-time boundary-layer slope `k_top Ts rho / w`, the larger channel, with `k_top = K_max` "
                 "(or `k` of the SMC) and `rho` the largest eigenvalue of `H^-1 H0` (nominal over true inertia); "
                 "inside the layer `s_{n+1} = (1 - slope) s_n`, stable below 2, below 1 with a one-sample delay "
                 "(docs/tuning.md); `inf` for `sign` switching")
        .Scored(),
    metric_rows::Pair("torque_peak_wheel", "N m", &RunMetrics::torque_peak_wheel,
                      "largest |tau_i| per wheel"),
    metric_rows::Number("traction_peak", "-", &RunMetrics::traction_peak,
                        "largest share of the traction its tyre can carry a wheel commanded, |tau_i| / (r mu_i N_i); "
                        "above 1 it slips")
        .Defined("the largest share of its tyre's traction a wheel commanded, `max over samples and wheels of "
                 "|tau_i| / (r mu_i N_i)`: `mu_i` the tyre friction (`plant.contact.tyre_friction`, or a friction "
                 "patch's), `N_i` the wheel's normal load (the reduced engine: the static split between the wheels "
                 "and the casters, `plant.contact.caster_distance`; MuJoCo: its contact force, low-passed over 20 "
                 "ms, a sample skipped while the tyre carries under a tenth of its static load); above 1 the tyre "
                 "slips ([contact.md](contact.md))")
        .Scored(),
    metric_rows::Number("odometry_drift", "m", &RunMetrics::odometry_drift,
                        "largest distance between the odometry's pose and the true one (0 when the pose is the truth)")
        .Defined("with `simulation.pose: odometry`, the largest distance between the pose the controller read and "
                 "the true `P0`; 0 with the true pose")
        .Scored(),
    metric_rows::Flag("diverged", &RunMetrics::diverged, "the run ended early (\"Divergence\" below)"),
    metric_rows::Text("divergence_reason", &RunMetrics::divergence_reason, "why it ended early (only when it did)"),
    metric_rows::Count("steps", &RunMetrics::steps, "control steps actually simulated"),
    metric_rows::Count("requested_steps", &RunMetrics::requested_steps, "control steps the run was asked for"),
};
inline constexpr int kMetricRowCount = static_cast<int>(std::size(kMetricRows));

/// Calls f(row, member) for every row, in order, with the member of `m` it
/// names (double&, double(&)[2], bool&, long&, std::string&; const with a
/// const RunMetrics).
template <typename M, typename F>
void ForEachMetric(M& m, F&& f) {
  for (const MetricRow& r : kMetricRows) {
    switch (r.kind) {
      case MetricRow::Kind::kNumber: f(r, m.*r.number); break;
      case MetricRow::Kind::kPair: f(r, m.*r.pair); break;
      case MetricRow::Kind::kFlag: f(r, m.*r.flag); break;
      case MetricRow::Kind::kCount: f(r, m.*r.count); break;
      case MetricRow::Kind::kText: f(r, m.*r.text); break;
    }
  }
}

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
