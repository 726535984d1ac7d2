#include "tuning/validation.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace asmc::tuning {

Problem LongHorizon::Validate() const {
  std::ostringstream os;
  if (!(std::isfinite(duration) && duration >= 0.0 && duration <= 1e5)) {
    os << "must be a number of seconds in [0, 1e5] (0 = no check; got " << duration << ")";
    return {"long_horizon.duration", os.str()};
  }
  if (members < 0) {
    os << "must be a whole number >= 0 (0 = all; got " << members << ")";
    return {"long_horizon.members", os.str()};
  }
  return {};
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
    // Equal neighbours (infinite ones too) need no interpolation.
    return v[lo] == v[hi] ? v[lo] : v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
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

namespace {

std::array<Stats, kMetricCount> MetricStats(const std::vector<RunMetrics>& runs) {
  std::array<Stats, kMetricCount> out{};
  for (int j = 0; j < kMetricCount; ++j) {
    std::vector<double> v;
    v.reserve(runs.size());
    for (const RunMetrics& m : runs) v.push_back(MetricValue(m, j));
    out[j] = Summarise(v);
  }
  return out;
}

/// The name of the first criterion a failing member breaks.
std::string ReasonKey(const FailureCriteria& criteria, const RunMetrics& m) {
  const std::string why = criteria.Why(m);
  return why.substr(0, why.find(' '));
}

}  // namespace

ValidationReport ValidateController(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                    const ObjectiveSpec& objective, const FailureCriteria& criteria,
                                    int threads, double beta, const LongHorizon& long_horizon,
                                    const std::function<void(std::size_t)>& progress, const RunContext& context) {
  ValidationReport r;
  r.beta = beta;
  std::size_t done = 0;
  // Members are independent: in pieces, for the progress, the same runs.
  auto run = [&](const Scenario& sc, const std::vector<EnsembleMember>& all) {
    if (!progress) return EvaluateEnsemble(sc, all, threads, nullptr, context);
    std::vector<RunMetrics> out;
    out.reserve(all.size());
    constexpr std::size_t kPiece = 256;
    for (std::size_t at = 0; at < all.size(); at += kPiece) {
      const auto end = all.begin() + static_cast<std::ptrdiff_t>(std::min(all.size(), at + kPiece));
      const std::vector<RunMetrics> piece =
          EvaluateEnsemble(sc, std::vector<EnsembleMember>(all.begin() + static_cast<std::ptrdiff_t>(at), end), threads,
                           nullptr, context);
      out.insert(out.end(), piece.begin(), piece.end());
      progress(done += piece.size());
    }
    return out;
  };
  r.runs = run(scenario, members);
  r.members = static_cast<int>(r.runs.size());
  if (long_horizon.Enabled()) {
    Scenario longer = scenario;
    longer.simulation.duration = long_horizon.duration;
    const std::size_t n = long_horizon.members > 0
                              ? std::min(members.size(), static_cast<std::size_t>(long_horizon.members))
                              : members.size();
    const std::vector<EnsembleMember> first(members.begin(), members.begin() + static_cast<std::ptrdiff_t>(n));
    r.long_runs = run(longer, first);
    r.long_members = static_cast<int>(n);
    r.long_duration = long_horizon.duration;
    r.long_stats = MetricStats(r.long_runs);
  }
  std::vector<double> costs;
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    const RunMetrics& m = r.runs[i];
    const bool fails_short = criteria.Fails(m);
    const bool fails_long = i < r.long_runs.size() && criteria.Fails(r.long_runs[i]);
    double margin = criteria.Margin(m);
    if (i < r.long_runs.size()) margin = std::max(margin, criteria.Margin(r.long_runs[i]));
    if (r.worst_member < 0 || margin > r.worst_margin) {
      r.worst_margin = margin;
      r.worst_member = static_cast<int>(i);
    }
    if (fails_short || fails_long) {
      ++r.failures;
      ++r.failure_reasons[ReasonKey(criteria, fails_short ? m : r.long_runs[i])];
    }
    r.long_failures += fails_long ? 1 : 0;
    r.diverged += m.diverged ? 1 : 0;
    costs.push_back(MemberCost(objective, m));
  }
  r.stats = MetricStats(r.runs);
  r.cost = Summarise(costs);
  r.objective = AggregateCosts(objective, costs);
  r.failure_share = r.members ? static_cast<double>(r.failures) / r.members : 0.0;
  r.failure_bound = FailureProbabilityBound(r.members, r.failures, beta);
  return r;
}

}  // namespace asmc::tuning
