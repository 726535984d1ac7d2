#include "tuning/objective.h"
#include "core/format.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace asmc::tuning {

std::string MetricNameList() {
  std::string out;
  for (const MetricInfo& m : kMetrics) out += (out.empty() ? "" : ", ") + std::string(m.name);
  return out;
}

int ParseMetric(const std::string& name) {
  const int j = MetricIndex(name);
  if (j < 0) throw std::invalid_argument("unknown metric '" + name + "' (one of " + MetricNameList() + ")");
  return j;
}

namespace {

}  // namespace

FailureCriteria::FailureCriteria() {
  max.fill(std::numeric_limits<double>::infinity());
  max[kTailMax] = 0.01;
  max[MetricIndex("chattering")] = 1e4;
  max[MetricIndex("gain_at_max")] = 0.05;
}

double FailureCriteria::Margin(const RunMetrics& m) const {
  if (m.diverged) {
    const double done = m.requested_steps > 0 ? static_cast<double>(m.steps) / m.requested_steps : 0.0;
    return 2.0 + (1.0 - std::clamp(done, 0.0, 1.0));
  }
  double margin = 0.0;
  for (int j = 0; j < kMetricCount; ++j)
    if (Limited(j)) margin = std::max(margin, MetricValue(m, j) / max[j]);
  return margin;
}

std::string FailureCriteria::Why(const RunMetrics& m) const {
  if (m.diverged) return "diverged (" + m.divergence_reason + ")";
  int worst = -1;  // the most exceeded limit
  for (int j = 0; j < kMetricCount; ++j)
    if (Limited(j) && MetricValue(m, j) > max[j] &&
        (worst < 0 || MetricValue(m, j) / max[j] > MetricValue(m, worst) / max[worst]))
      worst = j;
  if (worst < 0) return {};
  return std::string(kMetrics[worst].name) + " " + FormatNumber(MetricValue(m, worst)) + " " + kMetrics[worst].unit + " > " +
         FormatNumber(max[worst]);
}

std::string FailureCriteria::Text() const {
  std::string out = "diverged";
  for (int j = 0; j < kMetricCount; ++j)
    if (Limited(j))
      out += std::string(", or ") + kMetrics[j].name + " > " + FormatNumber(max[j]) +
             (std::string(kMetrics[j].unit) == "-" ? "" : std::string(" ") + kMetrics[j].unit);
  return out;
}

Problem FailureCriteria::Validate() const {
  for (int j = 0; j < kMetricCount; ++j)
    if (!(max[j] > 0.0))
      return {std::string("criteria.") + kMetrics[j].name,
              "the limit must be a number > 0, or none (got " + FormatNumber(max[j]) + ")"};
  return {};
}

ObjectiveSpec::ObjectiveSpec() {
  for (int j = 0; j < kMetricCount; ++j) weights[j] = kMetrics[j].default_weight;
}

Problem ObjectiveSpec::Validate() const {
  for (int j = 0; j < kMetricCount; ++j)
    if (!(std::isfinite(weights[j]) && weights[j] >= 0.0))
      return {std::string("objective.weights.") + kMetrics[j].name,
              "must be a finite number >= 0 (got " + FormatNumber(weights[j]) + ")"};
  if ((aggregate == Aggregate::kCvar && !(level >= 0.0 && level < 1.0)) ||
      (aggregate == Aggregate::kQuantile && !(level >= 0.0 && level <= 1.0)))
    return {"objective.aggregate", std::string("level must be in ") +
                                       (aggregate == Aggregate::kCvar ? "[0, 1)" : "[0, 1]") + " (got " + FormatNumber(level) +
                                       ")"};
  if (!(std::isfinite(divergence_penalty) && divergence_penalty > 0.0))
    return {"objective.divergence_penalty", "must be a finite number > 0"};
  for (const MetricLimit& l : limits) {
    if (l.metric < 0 || l.metric >= kMetricCount) return {"constraints", "unknown metric"};
    if (!(std::isfinite(l.max) && l.max > 0.0))
      return {std::string("constraints.") + kMetrics[l.metric].name + "_max",
              "must be a finite number > 0 (got " + FormatNumber(l.max) + ")"};
  }
  if (Problem m = criteria.Validate()) return m;
  if (!(failure_margin > 0.0 && failure_margin <= 1.0))
    return {"constraints.failure_margin", "must be in (0, 1] (got " + FormatNumber(failure_margin) + ")"};
  if (!(std::isfinite(constraint_penalty) && constraint_penalty >= 0.0))
    return {"constraints.penalty", "must be a finite number >= 0"};
  return {};
}

double ObjectiveSpec::WorstLimit(int metric) const {
  for (const MetricLimit& l : limits)
    if (l.metric == metric && l.of == LimitOf::kWorst) return l.max;
  return std::numeric_limits<double>::infinity();
}

void ObjectiveSpec::SetWorstLimit(int metric, double max) {
  for (auto it = limits.begin(); it != limits.end(); ++it) {
    if (it->metric == metric && it->of == LimitOf::kWorst) {
      if (std::isfinite(max))
        it->max = max;
      else
        limits.erase(it);
      return;
    }
  }
  if (std::isfinite(max)) limits.push_back({metric, LimitOf::kWorst, max});
}

std::vector<std::string> ObjectiveSpec::LimitTexts() const {
  std::vector<std::string> out;
  for (const MetricLimit& l : limits)
    out.push_back(std::string(kMetrics[l.metric].name) + " <= " + FormatNumber(l.max) + " " + kMetrics[l.metric].unit +
                  (l.of == LimitOf::kWorst ? " (worst member)" : " (" + AggregateText() + " over members)"));
  if (no_failures)
    out.push_back("no member fails (" + criteria.Text() + ")" +
                  (failure_margin < 1.0 ? ", with every value below " + FormatNumber(failure_margin) + " of its limit" : ""));
  return out;
}

std::vector<std::string> BrokenBounds(const Score& score, const ObjectiveSpec& spec) {
  std::vector<std::string> out;
  const std::vector<std::string> texts = spec.LimitTexts();
  // A relative excess below 1e-9 is rounding, not a broken bound.
  for (std::size_t k = 0; k < score.constraints.size() && k < texts.size(); ++k) {
    const double g = score.constraints[k];
    if (!(g > 1e-9)) continue;
    if (k < spec.limits.size()) {
      const MetricLimit& l = spec.limits[k];
      const std::string unit = kMetrics[l.metric].unit;
      out.push_back(texts[k] + ": reached " + FormatNumber(l.max * (1.0 + g)) + (unit == "-" ? "" : " " + unit) + " (" +
                    FormatNumber(100.0 * g) + " % over)");
    } else {
      out.push_back(texts[k] + ": the worst member reaches " + FormatNumber(spec.failure_margin * (1.0 + g)) +
                    " of a limit");
    }
  }
  return out;
}

std::string ObjectiveSpec::AggregateText() const {
  std::ostringstream os;
  switch (aggregate) {
    case Aggregate::kMean:
      os << "mean";
      break;
    case Aggregate::kCvar:
      os << "cvar:" << level;
      break;
    case Aggregate::kQuantile:
      os << "quantile:" << level;
      break;
    case Aggregate::kWorst:
      os << "worst";
      break;
  }
  return os.str();
}

std::string ObjectiveSpec::Text() const {
  std::ostringstream os;
  os << AggregateText();
  for (int j = 0; j < kMetricCount; ++j)
    if (weights[j] != 0.0) os << "," << kMetrics[j].name << "=" << weights[j];
  return os.str();
}

int ObjectiveSpec::ConstraintCount() const { return static_cast<int>(limits.size()) + (no_failures ? 1 : 0); }

namespace {

double NumberIn(const std::string& text, const std::string& what) {
  double v = 0.0;
  if (!ParseFiniteNumber(text, &v))
    throw std::invalid_argument(what + ": '" + text + "' is not a number");
  return v;
}

}  // namespace

ObjectiveSpec ParseObjectiveSpec(const std::string& text, const ObjectiveSpec& base) {
  const std::string allowed =
      "expected AGG[,metric=weight]... with AGG one of mean, cvar:ALPHA (0 <= ALPHA < 1), quantile:Q (0 <= Q "
      "<= 1), worst, and metric one of " +
      MetricNameList();
  ObjectiveSpec spec = base;
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ',');) parts.push_back(p);
  if (parts.empty() || parts[0].empty()) throw std::invalid_argument("empty objective; " + allowed);
  const std::string& agg = parts[0];
  if (agg == "mean") {
    spec.aggregate = Aggregate::kMean;
  } else if (agg == "worst") {
    spec.aggregate = Aggregate::kWorst;
  } else if (agg.rfind("cvar:", 0) == 0) {
    spec.aggregate = Aggregate::kCvar;
    spec.level = NumberIn(agg.substr(5), "cvar level");
    if (!(spec.level >= 0.0 && spec.level < 1.0))
      throw std::invalid_argument("'" + agg + "': the cvar level must be in [0, 1)");
  } else if (agg.rfind("quantile:", 0) == 0) {
    spec.aggregate = Aggregate::kQuantile;
    spec.level = NumberIn(agg.substr(9), "quantile level");
    if (!(spec.level >= 0.0 && spec.level <= 1.0))
      throw std::invalid_argument("'" + agg + "': the quantile level must be in [0, 1]");
  } else {
    throw std::invalid_argument("unknown aggregate '" + agg + "'; " + allowed);
  }
  for (std::size_t k = 1; k < parts.size(); ++k) {
    const std::size_t eq = parts[k].find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("'" + parts[k] + "' is not metric=weight; " + allowed);
    const std::string name = parts[k].substr(0, eq);
    const int j = MetricIndex(name);
    if (j < 0) throw std::invalid_argument("unknown metric '" + name + "'; " + allowed);
    const double w = NumberIn(parts[k].substr(eq + 1), "weight of " + name);
    if (w < 0.0) throw std::invalid_argument("weight of " + name + " must be >= 0");
    spec.weights[j] = w;
  }
  return spec;
}

double MemberCost(const ObjectiveSpec& spec, const RunMetrics& m) {
  if (m.diverged) {
    // Earlier divergence costs more, so the search still sees a slope.
    const double done = m.requested_steps > 0 ? static_cast<double>(m.steps) / m.requested_steps : 0.0;
    return spec.divergence_penalty * (2.0 - std::clamp(done, 0.0, 1.0));
  }
  double c = 0.0;
  for (int j = 0; j < kMetricCount; ++j)
    if (spec.weights[j] != 0.0) c += spec.weights[j] * MetricValue(m, j);
  return c;
}

double AggregateCosts(const ObjectiveSpec& spec, std::vector<double> costs) {
  if (costs.empty()) return 0.0;
  const std::size_t n = costs.size();
  switch (spec.aggregate) {
    case Aggregate::kMean: {
      double s = 0.0;
      for (double c : costs) s += c;
      return s / static_cast<double>(n);
    }
    case Aggregate::kWorst:
      return *std::max_element(costs.begin(), costs.end());
    case Aggregate::kCvar: {
      // Mean of the worst (1 - alpha) share, at least one member.
      std::sort(costs.begin(), costs.end(), std::greater<>());
      const auto k =
          std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil((1.0 - spec.level) * n - 1e-9)));
      double s = 0.0;
      for (std::size_t i = 0; i < k; ++i) s += costs[i];
      return s / static_cast<double>(k);
    }
    case Aggregate::kQuantile: {
      // Linear interpolation between order statistics (type 7).
      std::sort(costs.begin(), costs.end());
      const double pos = spec.level * static_cast<double>(n - 1);
      const auto lo = static_cast<std::size_t>(std::floor(pos));
      const std::size_t hi = std::min(n - 1, lo + 1);
      return costs[lo] + (pos - static_cast<double>(lo)) * (costs[hi] - costs[lo]);
    }
  }
  return 0.0;
}

namespace {

/// A member's value for a limit: a diverged member counts as twice the
/// limit, and so does a member that has not converged for the convergence
/// time (its last time above the tolerance is not a convergence time).
double LimitedValue(const MetricLimit& l, const RunMetrics& m) {
  if (m.diverged || (l.metric == kConvergence && !m.converged)) return 2.0 * l.max;
  return MetricValue(m, l.metric);
}

}  // namespace

Score ScoreEnsemble(const ObjectiveSpec& spec, const std::vector<RunMetrics>& members) {
  Score s;
  s.member_costs.reserve(members.size());
  for (std::size_t i = 0; i < members.size(); ++i) {
    const RunMetrics& m = members[i];
    const double c = MemberCost(spec, m);
    s.member_costs.push_back(c);
    if (s.worst_member < 0 || c > s.worst_cost) {
      s.worst_cost = c;
      s.worst_member = static_cast<int>(i);
    }
    s.diverged += m.diverged ? 1 : 0;
    const double margin = spec.criteria.Margin(m);
    s.worst_margin = std::max(s.worst_margin, margin);
    s.failures += margin > 1.0 ? 1 : 0;
    for (int j = 0; j < kMetricCount; ++j) s.mean[j] += MetricValue(m, j) / static_cast<double>(members.size());
  }
  for (int j = 0; j < kMetricCount; ++j) s.contribution[j] = spec.weights[j] != 0.0 ? spec.weights[j] * s.mean[j] : 0.0;
  s.cost = AggregateCosts(spec, s.member_costs);
  for (const MetricLimit& l : spec.limits) {
    std::vector<double> v;
    v.reserve(members.size());
    for (const RunMetrics& m : members) v.push_back(LimitedValue(l, m));
    const double stat =
        l.of == LimitOf::kWorst ? (v.empty() ? 0.0 : *std::max_element(v.begin(), v.end())) : AggregateCosts(spec, v);
    s.constraints.push_back(stat / l.max - 1.0);
  }
  if (spec.no_failures) s.constraints.push_back(s.worst_margin / spec.failure_margin - 1.0);
  s.penalised = s.cost;
  for (double g : s.constraints) s.penalised += spec.constraint_penalty * std::max(0.0, g);
  return s;
}

}  // namespace asmc::tuning
