#pragma once
/// Scoring a gain set on held-out plants: statistics of every metric, the
/// share of failing members and the binomial (scenario-approach) bound on
/// the failure probability.

#include <array>
#include <limits>
#include <map>
#include <string>
#include <functional>
#include <vector>

#include "core/ensemble.h"
#include "core/scenario.h"
#include "tuning/objective.h"

namespace asmc::tuning {

/// An extra check at a long horizon, where gain windup shows (0 = none).
struct LongHorizon {
  double duration = 0.0;  ///< [s]
  int members = 0;        ///< how many of the members (the first ones); 0 = all
  bool Enabled() const { return duration > 0.0; }
  Problem Validate() const;
};

struct Stats {
  double mean = 0, median = 0, p90 = 0, worst = 0;
};
/// Mean, median, 90th percentile (linear interpolation) and max.
Stats Summarise(std::vector<double> values);

/// Upper bound eps on the failure probability that holds with confidence
/// 1 - beta after k failures in n independent members: the eps at which
/// P[Binomial(n, eps) <= k] = beta (exact one-sided Clopper-Pearson bound;
/// for k = 0 it is 1 - beta^(1/n) <= ln(1/beta) / n).
double FailureProbabilityBound(int n, int k, double beta);

struct ValidationReport {
  int members = 0;
  int failures = 0;  ///< at the horizon or, when checked, at the long horizon
  int diverged = 0;
  int long_members = 0;   ///< members run at the long horizon
  int long_failures = 0;  ///< of those, failures at the long horizon
  double long_duration = 0.0;
  /// Failures by first reason ("diverged", "chattering", ...), at either horizon.
  std::map<std::string, int> failure_reasons;
  double worst_margin = 0.0;  ///< largest member margin (a member fails above 1)
  int worst_member = -1;
  double failure_share = 0;
  double beta = 1e-3;
  double failure_bound = 1;  ///< with confidence 1 - beta
  std::array<Stats, kMetricCount> stats{};
  Stats cost;            ///< per-member objective cost
  double objective = 0;  ///< aggregated objective (the tuning spec)
  std::vector<RunMetrics> runs;
  std::vector<RunMetrics> long_runs;
  std::array<Stats, kMetricCount> long_stats{};
};

/// Scores a controller on members; with a long horizon, the first members
/// run again that long, and a member fails when it fails at either horizon.
/// `progress`, when given, is called with the members run so far (the long
/// horizon's counted again), the members then run in pieces; the results
/// are the same.
ValidationReport ValidateController(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                    const ObjectiveSpec& objective, const FailureCriteria& criteria,
                                    int threads, double beta = 1e-3, const LongHorizon& long_horizon = {},
                                    const std::function<void(std::size_t)>& progress = {},
                                    const RunContext& context = {});

}  // namespace asmc::tuning
