#pragma once
/// The tuning objective: a weighted sum of per-run metrics for each
/// ensemble member, aggregated over the ensemble, with optional hard limits.
/// Weights multiply metrics in SI units (docs/tuning.md gives each unit).

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "core/metrics.h"

namespace asmc::tuning {

/// Metrics a weight can be put on, in the order of kMetricNames.
enum class Metric {
  kTailRms,
  kTailMax,
  kIse,
  kIae,
  kEffort,
  kTorqueRms,
  kTorquePeak,
  kChattering,
  kConvergence,
  kReaching,
  kCount
};
inline constexpr int kMetricCount = static_cast<int>(Metric::kCount);
/// Spec names and units of the metrics.
inline constexpr const char* kMetricNames[kMetricCount] = {
    "tail_rms",   "tail_max",    "ise",        "iae",         "effort",
    "torque_rms", "torque_peak", "chattering", "convergence", "reaching"};
inline constexpr const char* kMetricUnits[kMetricCount] = {"m",   "m",   "m^2 s", "m s", "N^2 m^2 s",
                                                           "N m", "N m", "N m/s", "s",   "s"};
double MetricValue(const RunMetrics& m, Metric which);

enum class Aggregate { kMean, kCvar, kQuantile, kWorst };

struct ObjectiveSpec {
  /// Defaults: 1 per mm of tail RMS error, 10 per m^2 s of ISE, 1 per
  /// 1000 N m/s of chattering, 1 per 1e5 N^2 m^2 s of effort, 0.1 per second
  /// of convergence time.
  std::array<double, kMetricCount> weights{1000.0, 0.0, 10.0, 0.0, 1e-5, 0.0, 0.0, 1e-3, 0.1, 0.0};
  Aggregate aggregate = Aggregate::kMean;
  double level = 0.0;                 ///< ALPHA of cvar, Q of quantile
  double divergence_penalty = 1.0e4;  ///< cost of a diverged member (scaled up the earlier it diverged)
  /// Hard limits (infinity = none): worst member's value must not exceed them.
  double torque_peak_max = std::numeric_limits<double>::infinity();       ///< [N m]
  double convergence_time_max = std::numeric_limits<double>::infinity();  ///< [s]
  double constraint_penalty =
      1.0e3;  ///< cost per unit relative violation when the algorithm takes no constraints

  std::string Validate() const;
  /// "mean", "cvar:0.9", ... (the aggregate part of a spec).
  std::string AggregateText() const;
  /// The full spec, e.g. "cvar:0.9,tail_rms=1000,ise=10".
  std::string Text() const;
  int ConstraintCount() const;
};

/// Parses "AGG[,metric=weight]..." with AGG one of mean, cvar:ALPHA,
/// quantile:Q, worst, on top of `base` (weights not named keep their value).
/// Throws std::invalid_argument with what is allowed.
ObjectiveSpec ParseObjectiveSpec(const std::string& text, const ObjectiveSpec& base = ObjectiveSpec{});

/// Cost of one member: weighted metrics, or the divergence penalty.
double MemberCost(const ObjectiveSpec& spec, const RunMetrics& m);
/// Aggregates member costs (mean, CVaR, quantile or worst).
double AggregateCosts(const ObjectiveSpec& spec, std::vector<double> costs);

/// The score of one candidate on the ensemble.
struct Score {
  double cost = 0.0;                                ///< aggregated member costs (before constraint penalties)
  double penalised = 0.0;                           ///< cost plus penalties for violated limits
  std::vector<double> constraints;                  ///< relative violations g <= 0 means satisfied
  std::array<double, kMetricCount> mean{};          ///< ensemble mean of each metric
  std::array<double, kMetricCount> contribution{};  ///< weight x mean, per metric
  int diverged = 0;
};

Score ScoreEnsemble(const ObjectiveSpec& spec, const std::vector<RunMetrics>& members);

}  // namespace asmc::tuning
