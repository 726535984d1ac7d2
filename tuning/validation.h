#pragma once
/// Scoring a gain set on held-out plants: statistics of every metric, the
/// share of failing members and the binomial (scenario-approach) bound on
/// the failure probability.

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "core/ensemble.h"
#include "core/scenario.h"
#include "tuning/objective.h"

namespace asmc::tuning {

/// A member fails when it diverges, its tail max error exceeds the
/// tolerance, or its peak torque exceeds the limit.
struct FailureCriteria {
  double tail_tolerance = 0.01;                                   ///< [m]
  double torque_limit = std::numeric_limits<double>::infinity();  ///< [N m]
  bool Fails(const RunMetrics& m) const;
  std::string Validate() const;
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
  int failures = 0;
  int diverged = 0;
  double failure_share = 0;
  double beta = 1e-3;
  double failure_bound = 1;  ///< with confidence 1 - beta
  std::array<Stats, kMetricCount> stats{};
  Stats cost;            ///< per-member objective cost
  double objective = 0;  ///< aggregated objective (the tuning spec)
  std::vector<RunMetrics> runs;
};

ValidationReport ValidateController(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                    const ObjectiveSpec& objective, const FailureCriteria& criteria,
                                    int threads, double beta = 1e-3);

}  // namespace asmc::tuning
