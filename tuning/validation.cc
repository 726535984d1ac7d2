#include "tuning/validation.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace asmc::tuning {

bool FailureCriteria::Fails(const RunMetrics& m) const {
  return m.diverged || m.tail_max_error > tail_tolerance || m.torque_peak > torque_limit;
}

std::string FailureCriteria::Validate() const {
  std::ostringstream os;
  if (!(std::isfinite(tail_tolerance) && tail_tolerance > 0.0))
    os << "tail tolerance: must be a finite number > 0 (got " << tail_tolerance << ")";
  else if (!(torque_limit > 0.0))
    os << "torque limit: must be a number > 0 (got " << torque_limit << ")";
  return os.str();
}

Stats Summarise(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  auto q = [&](double p) {
    const double pos = p * static_cast<double>(n - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(n - 1, lo + 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  for (double x : v) s.mean += x / static_cast<double>(n);
  s.median = q(0.5);
  s.p90 = q(0.9);
  s.worst = v.back();
  return s;
}

namespace {

/// P[Binomial(n, p) <= k], summed in log space for large n.
double BinomialCdf(int n, int k, double p) {
  if (p <= 0.0) return 1.0;
  if (p >= 1.0) return k >= n ? 1.0 : 0.0;
  double total = 0.0;
  const double lp = std::log(p), lq = std::log1p(-p);
  for (int i = 0; i <= k; ++i) {
    const double lc = std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0);
    total += std::exp(lc + i * lp + (n - i) * lq);
  }
  return std::min(1.0, total);
}

}  // namespace

double FailureProbabilityBound(int n, int k, double beta) {
  if (n <= 0) return 1.0;
  if (k >= n) return 1.0;
  if (k == 0) return -std::expm1(std::log(beta) / n);  // 1 - beta^(1/n)
  double lo = 0.0, hi = 1.0;                           // the CDF falls as p grows
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (BinomialCdf(n, k, mid) > beta)
      lo = mid;
    else
      hi = mid;
  }
  return hi;
}

ValidationReport ValidateController(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                    const ObjectiveSpec& objective, const FailureCriteria& criteria,
                                    int threads, double beta) {
  ValidationReport r;
  r.beta = beta;
  r.runs = EvaluateEnsemble(scenario, members, threads);
  r.members = static_cast<int>(r.runs.size());
  std::vector<double> costs;
  for (const RunMetrics& m : r.runs) {
    r.failures += criteria.Fails(m) ? 1 : 0;
    r.diverged += m.diverged ? 1 : 0;
    costs.push_back(MemberCost(objective, m));
  }
  for (int j = 0; j < kMetricCount; ++j) {
    std::vector<double> v;
    for (const RunMetrics& m : r.runs) v.push_back(MetricValue(m, static_cast<Metric>(j)));
    r.stats[j] = Summarise(v);
  }
  r.cost = Summarise(costs);
  r.objective = AggregateCosts(objective, costs);
  r.failure_share = r.members ? static_cast<double>(r.failures) / r.members : 0.0;
  r.failure_bound = FailureProbabilityBound(r.members, r.failures, beta);
  return r;
}

}  // namespace asmc::tuning
