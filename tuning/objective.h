#pragma once
/// The tuning objective: a weighted sum of per-run metrics for each
/// ensemble member, aggregated over the ensemble, with hard limits; and the
/// failure criteria that say when a member fails. Weights multiply metrics
/// in SI units (docs/tuning.md gives each unit).

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "core/metrics.h"
#include "core/problem.h"

namespace asmc::tuning {

/// One metric an objective, a limit or a failure criterion can name: a
/// scored row of core/metrics.h's kMetricRows, under the row's name.
struct MetricInfo {
  const char* name;
  const char* unit;
  double default_weight;  ///< in the default objective
  const MetricRow* row;
  const char* meaning;
};

inline constexpr int kMetricCount = [] {
  int n = 0;
  for (const MetricRow& r : kMetricRows) n += r.scored ? 1 : 0;
  return n;
}();
/// The scored rows, in the rows' order: a metric is its row (adding a
/// metric is adding a row there).
inline constexpr std::array<MetricInfo, kMetricCount> kMetrics = [] {
  std::array<MetricInfo, kMetricCount> out{};
  int j = 0;
  for (const MetricRow& r : kMetricRows)
    if (r.scored) out[static_cast<std::size_t>(j++)] = {r.name, r.unit, r.default_weight, &r, r.meaning};
  return out;
}();

/// Index of a metric by name, -1 when unknown.
constexpr int MetricIndex(std::string_view name) {
  for (int j = 0; j < kMetricCount; ++j)
    if (name == kMetrics[j].name) return j;
  return -1;
}
inline constexpr int kTailMax = MetricIndex("tail_max");
inline constexpr int kConvergence = MetricIndex("convergence");
static_assert(kTailMax >= 0 && kConvergence >= 0);

inline double MetricValue(const RunMetrics& m, int metric) { return kMetrics[static_cast<std::size_t>(metric)].row->Value(m); }
/// "tail_rms, tail_max, ..." for messages.
std::string MetricNameList();
/// The metric a name gives; throws std::invalid_argument naming the valid ones.
int ParseMetric(const std::string& name);

enum class Aggregate { kMean, kCvar, kQuantile, kWorst };

/// When a member fails: it diverges, or a metric exceeds its limit. The
/// margin of a member is the largest value / limit over the limited
/// metrics, so a member fails exactly when its margin exceeds 1.
struct FailureCriteria {
  std::array<double, kMetricCount> max;  ///< +infinity: no limit
  /// The defaults: tail_max 0.01 m, chattering 1e4 N m/s, gain_at_max 0.05.
  FailureCriteria();
  bool Limited(int metric) const { return max[metric] < std::numeric_limits<double>::infinity(); }
  /// value / limit, the largest; a diverged member scores 2 + the share of
  /// the run it did not complete.
  double Margin(const RunMetrics& m) const;
  bool Fails(const RunMetrics& m) const { return Margin(m) > 1.0; }
  /// Why a member fails, by its most exceeded limit ("chattering 3.1e4 N m/s
  /// > 2000"), empty if it does not.
  std::string Why(const RunMetrics& m) const;
  /// "diverged, or tail_max > 0.01 m, or chattering > 2000 N m/s".
  std::string Text() const;
  Problem Validate() const;
};

/// Which ensemble statistic a limit bounds.
enum class LimitOf { kWorst, kAggregate };

/// A hard limit on a metric: its worst member, or its aggregate over the
/// ensemble (the objective's aggregate), must not exceed `max`.
struct MetricLimit {
  int metric = 0;
  LimitOf of = LimitOf::kWorst;
  double max = 0.0;
};

struct ObjectiveSpec {
  ObjectiveSpec();
  std::array<double, kMetricCount> weights;  ///< defaults: MetricInfo::default_weight
  Aggregate aggregate = Aggregate::kMean;
  double level = 0.0;                 ///< ALPHA of cvar, Q of quantile
  double divergence_penalty = 1.0e4;  ///< cost of a diverged member (scaled up the earlier it diverged)
  /// Hard limits (relative violations g = value / max - 1 <= 0).
  std::vector<MetricLimit> limits;
  /// Also a limit: every member within `criteria`, with room to spare: the
  /// worst member's margin must not exceed `failure_margin` (<= 1).
  bool no_failures = false;
  double failure_margin = 1.0;
  FailureCriteria criteria;
  double constraint_penalty = 1.0e3;  ///< cost per unit relative violation when the algorithm takes no constraints

  Problem Validate() const;
  /// "mean", "cvar:0.9", ... (the aggregate part of a spec).
  std::string AggregateText() const;
  /// The full spec, e.g. "cvar:0.9,tail_rms=1000,ise=10".
  std::string Text() const;
  int ConstraintCount() const;
  /// The limit on a metric's worst member, +infinity when there is none.
  double WorstLimit(int metric) const;
  /// Sets (or with +infinity removes) the limit on a metric's worst member.
  void SetWorstLimit(int metric, double max);
  /// "torque_peak <= 200 N m (worst member)", one entry per limit.
  std::vector<std::string> LimitTexts() const;
};

/// Parses "AGG[,metric=weight]..." with AGG one of mean, cvar:ALPHA,
/// quantile:Q, worst, on top of `base` (weights not named keep their value).
/// Throws std::invalid_argument with what is allowed.
ObjectiveSpec ParseObjectiveSpec(const std::string& text, const ObjectiveSpec& base = ObjectiveSpec{});

/// Cost of one member: weighted metrics, or the divergence penalty.
double MemberCost(const ObjectiveSpec& spec, const RunMetrics& m);
/// Aggregates member values (mean, CVaR, quantile or worst).
double AggregateCosts(const ObjectiveSpec& spec, std::vector<double> costs);

/// The score of one candidate on the ensemble.
struct Score {
  double cost = 0.0;                                ///< aggregated member costs (before constraint penalties)
  double penalised = 0.0;                           ///< cost plus penalties for violated limits
  std::vector<double> constraints;                  ///< relative violations g <= 0 means satisfied
  std::array<double, kMetricCount> mean{};          ///< ensemble mean of each metric
  std::array<double, kMetricCount> contribution{};  ///< weight x mean, per metric
  std::vector<double> member_costs;                 ///< per member, in member order
  int diverged = 0;
  int failures = 0;            ///< members that fail spec.criteria
  double worst_margin = 0.0;   ///< the largest member margin
  double worst_cost = 0.0;     ///< the largest member cost
  int worst_member = -1;       ///< index of that member
};

/// The bounds of `spec` (its limits, then no_failures) that a scored set
/// breaks, each as one line: the bound, the value reached and by how much
/// it exceeds the bound. Empty when every bound holds.
std::vector<std::string> BrokenBounds(const Score& score, const ObjectiveSpec& spec);

Score ScoreEnsemble(const ObjectiveSpec& spec, const std::vector<RunMetrics>& members);

}  // namespace asmc::tuning
