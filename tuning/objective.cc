#include "tuning/objective.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace asmc::tuning {

double MetricValue(const RunMetrics& m, Metric which) {
  switch (which) {
    case Metric::kTailRms:
      return m.tail_rms_error;
    case Metric::kTailMax:
      return m.tail_max_error;
    case Metric::kIse:
      return m.ise;
    case Metric::kIae:
      return m.iae;
    case Metric::kEffort:
      return m.effort;
    case Metric::kTorqueRms:
      return m.torque_rms;
    case Metric::kTorquePeak:
      return m.torque_peak;
    case Metric::kChattering:
      return m.chattering;
    case Metric::kConvergence:
      return m.convergence_time;
    case Metric::kReaching:
      return m.reaching_time;
    case Metric::kCount:
      break;
  }
  return 0.0;
}

std::string ObjectiveSpec::Validate() const {
  std::ostringstream os;
  for (int j = 0; j < kMetricCount; ++j) {
    if (!(std::isfinite(weights[j]) && weights[j] >= 0.0)) {
      os << "objective.weights." << kMetricNames[j] << ": must be a finite number >= 0 (got " << weights[j]
         << ")";
      return os.str();
    }
  }
  if ((aggregate == Aggregate::kCvar && !(level >= 0.0 && level < 1.0)) ||
      (aggregate == Aggregate::kQuantile && !(level >= 0.0 && level <= 1.0))) {
    os << "objective.aggregate: level must be in " << (aggregate == Aggregate::kCvar ? "[0, 1)" : "[0, 1]")
       << " (got " << level << ")";
    return os.str();
  }
  if (!(std::isfinite(divergence_penalty) && divergence_penalty > 0.0))
    return "objective.divergence_penalty: must be a finite number > 0";
  if (!(torque_peak_max > 0.0)) return "constraints.torque_peak_max: must be a number > 0";
  if (!(convergence_time_max > 0.0)) return "constraints.convergence_time_max: must be a number > 0";
  if (!(std::isfinite(constraint_penalty) && constraint_penalty >= 0.0))
    return "constraints.penalty: must be a finite number >= 0";
  return {};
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
    if (weights[j] != 0.0) os << "," << kMetricNames[j] << "=" << weights[j];
  return os.str();
}

int ObjectiveSpec::ConstraintCount() const {
  return (std::isfinite(torque_peak_max) ? 1 : 0) + (std::isfinite(convergence_time_max) ? 1 : 0);
}

namespace {

double ParseNumber(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw std::invalid_argument(what + ": '" + text + "' is not a number");
  return v;
}

}  // namespace

ObjectiveSpec ParseObjectiveSpec(const std::string& text, const ObjectiveSpec& base) {
  const std::string allowed =
      "expected AGG[,metric=weight]... with AGG one of mean, cvar:ALPHA (0 <= ALPHA < 1), quantile:Q (0 <= Q "
      "<= 1), "
      "worst, and metric one of tail_rms, tail_max, ise, iae, effort, torque_rms, torque_peak, chattering, "
      "convergence, reaching";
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
    spec.level = ParseNumber(agg.substr(5), "cvar level");
    if (!(spec.level >= 0.0 && spec.level < 1.0))
      throw std::invalid_argument("'" + agg + "': the cvar level must be in [0, 1)");
  } else if (agg.rfind("quantile:", 0) == 0) {
    spec.aggregate = Aggregate::kQuantile;
    spec.level = ParseNumber(agg.substr(9), "quantile level");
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
    const auto it = std::find(std::begin(kMetricNames), std::end(kMetricNames), name);
    if (it == std::end(kMetricNames))
      throw std::invalid_argument("unknown metric '" + name + "'; " + allowed);
    const double w = ParseNumber(parts[k].substr(eq + 1), "weight of " + name);
    if (w < 0.0) throw std::invalid_argument("weight of " + name + " must be >= 0");
    spec.weights[static_cast<std::size_t>(it - std::begin(kMetricNames))] = w;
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
    if (spec.weights[j] != 0.0) c += spec.weights[j] * MetricValue(m, static_cast<Metric>(j));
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

Score ScoreEnsemble(const ObjectiveSpec& spec, const std::vector<RunMetrics>& members) {
  Score s;
  std::vector<double> costs;
  costs.reserve(members.size());
  double worst_peak = 0.0, worst_conv = 0.0;
  for (const RunMetrics& m : members) {
    costs.push_back(MemberCost(spec, m));
    s.diverged += m.diverged ? 1 : 0;
    for (int j = 0; j < kMetricCount; ++j)
      s.mean[j] += MetricValue(m, static_cast<Metric>(j)) / members.size();
    worst_peak = std::max(worst_peak, m.diverged ? 2.0 * spec.torque_peak_max : m.torque_peak);
    worst_conv = std::max(worst_conv,
                          m.diverged || !m.converged ? 2.0 * spec.convergence_time_max : m.convergence_time);
  }
  for (int j = 0; j < kMetricCount; ++j) s.contribution[j] = spec.weights[j] * s.mean[j];
  s.cost = AggregateCosts(spec, costs);
  if (std::isfinite(spec.torque_peak_max)) s.constraints.push_back(worst_peak / spec.torque_peak_max - 1.0);
  if (std::isfinite(spec.convergence_time_max))
    s.constraints.push_back(worst_conv / spec.convergence_time_max - 1.0);
  s.penalised = s.cost;
  for (double g : s.constraints) s.penalised += spec.constraint_penalty * std::max(0.0, g);
  return s;
}

}  // namespace asmc::tuning
