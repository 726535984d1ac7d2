#include "tuning/stress.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace asmc::tuning {

const char* ToString(StressTarget t) { return NameOf(kStressTargetNames, t); }

bool ParseStressTarget(const std::string& text, StressTarget* out) {
  return ParseNamed(kStressTargetNames, text, out);
}

Problem StressOptions::Validate() const {
  if (Problem m = search.Validate()) return m.In("search");
  if (noise_seeds < 1 || noise_seeds > 1000000000) return {"noise_seeds", "must be a whole number in [1, 1e9]"};
  if (sampled < 1 || sampled > 1000000) return {"sampled", "must be a whole number of members in [1, 1000000]"};
  if (threads < 0) return {"threads", "must be >= 0 (0 = all cores)"};
  return {};
}

double StressResult::Ratio() const {
  return sampled_worst.value != 0.0 ? worst.value / sampled_worst.value : 0.0;
}

Adversary::Adversary(const Scenario& scenario, const ObjectiveSpec& objective, const StressOptions& options)
    : scenario_(scenario), objective_(objective), options_(options) {
  if (std::string m = scenario.Validate(); !m.empty()) throw std::invalid_argument(m);
  if (std::string m = objective.Validate(); !m.empty()) throw std::invalid_argument(m);
  if (std::string m = options.Validate(); !m.empty()) throw std::invalid_argument(m);
  if (scenario.ensemble.gaussian.Enabled())
    throw std::invalid_argument(
        "ensemble: a stress search needs an uncertainty box, and this scenario's ensemble is a Gaussian "
        "(from an identified plant); give the box with ensemble.m_c ... ensemble.F_s");
  for (const auto& [p, r] : scenario.ensemble.box.Ordered()) {
    if (!(r.hi > r.lo)) continue;
    for (int w = 0; w < (p->per_wheel ? 2 : 1); ++w) {
      vars_.push_back({p, w});
      names_.push_back(p->Name(w));
      lower_.push_back(r.lo);
      upper_.push_back(r.hi);
    }
  }
  const Range& ts = scenario.ensemble.control_period;
  if (scenario.ensemble.DrawsControlPeriod() && ts.hi > ts.lo) {
    vars_.push_back({nullptr, 0});
    names_.push_back("control_period");
    lower_.push_back(ts.lo);
    upper_.push_back(ts.hi);
  }
  if (vars_.empty())
    throw std::invalid_argument(
        "ensemble: no box to search: every range of the box and of ensemble.control_period is a single value");
  if (scenario.simulation.noise.Enabled()) {
    vars_.push_back({nullptr, 1});
    names_.push_back("noise_seed");
    lower_.push_back(0.0);
    upper_.push_back(1.0);
  }
}

EnsembleMember Adversary::Decode(const std::vector<double>& x) const {
  if (x.size() != vars_.size()) throw InternalError("Adversary::Decode: decision vector of the wrong size");
  EnsembleMember m;
  m.plant = scenario_.plant;
  m.noise_seed = MixSeed(options_.sampled_seed, 5000000);
  m.label = "adversary";
  // Parameters the box holds at a single value take it.
  for (const auto& [p, r] : scenario_.ensemble.box.Ordered())
    if (!(r.hi > r.lo))
      for (int w = 0; w < (p->per_wheel ? 2 : 1); ++w) p->set(m.plant, w, r.lo);
  if (scenario_.ensemble.DrawsControlPeriod()) m.control_period = scenario_.ensemble.control_period.lo;
  for (std::size_t j = 0; j < x.size(); ++j) {
    const double v = std::clamp(x[j], lower_[j], upper_[j]);
    const Variable& var = vars_[j];
    if (var.param) {
      var.param->set(m.plant, var.wheel, v);
    } else if (var.wheel == 0) {
      m.control_period = v;
    } else {
      const auto k = std::min<std::uint64_t>(static_cast<std::uint64_t>(v * options_.noise_seeds),
                                             static_cast<std::uint64_t>(options_.noise_seeds - 1));
      m.noise_seed = MixSeed(options_.sampled_seed, 5000000 + k);
    }
  }
  return m;
}

std::vector<double> Adversary::Encode(const EnsembleMember& m) const {
  std::vector<double> x(vars_.size());
  for (std::size_t j = 0; j < x.size(); ++j) {
    const Variable& var = vars_[j];
    double v = 0.5;  // a sampled member's own noise seed has no index in the searched set
    if (var.param)
      v = var.param->get(m.plant, var.wheel);
    else if (var.wheel == 0)
      v = m.control_period > 0.0 ? m.control_period : scenario_.simulation.control_period;
    x[j] = std::clamp(v, lower_[j], upper_[j]);
  }
  return x;
}

StressPoint Adversary::Score(const EnsembleMember& member) const {
  StressPoint p;
  p.member = member;
  p.metrics = EvaluateEnsembleScalar(scenario_, {member}, 1).front();
  p.cost = MemberCost(objective_, p.metrics);
  p.margin = objective_.criteria.Margin(p.metrics);
  p.value = options_.target == StressTarget::kObjective ? p.cost : p.margin;
  return p;
}

StressResult Adversary::Run(const std::vector<EvalRecord>& replay, double time_offset) {
  StressResult r;
  r.variable_names = names_;
  r.lower = lower_;
  r.upper = upper_;
  // The sample: members drawn from the box, as a validation would.
  const std::vector<EnsembleMember> sample =
      DrawHeldOut(scenario_.plant, scenario_.ensemble, options_.sampled, options_.sampled_seed);
  const std::vector<RunMetrics> runs = EvaluateEnsemble(scenario_, sample, options_.threads, nullptr, [&] {
    RunContext c = context;
    if (c.stop == nullptr) c.stop = stop_flag;
    return c;
  }());
  r.sampled = static_cast<int>(sample.size());
  for (std::size_t i = 0; i < sample.size(); ++i) {
    StressPoint p;
    p.member = sample[i];
    p.metrics = runs[i];
    p.cost = MemberCost(objective_, runs[i]);
    p.margin = objective_.criteria.Margin(runs[i]);
    p.value = options_.target == StressTarget::kObjective ? p.cost : p.margin;
    r.sampled_failures += p.margin > 1.0 ? 1 : 0;
    if (i == 0 || p.value > r.sampled_worst.value) r.sampled_worst = p;
  }
  const std::vector<double> x0 = start_.empty() ? Encode(r.sampled_worst.member) : start_;
  Search search(lower_, upper_, x0, 0, options_.search);
  search.on_evaluation = on_evaluation;
  search.stop_flag = stop_flag;
  r.search = search.Run(
      [this](const std::vector<double>& x) {
        const StressPoint p = Score(Decode(x));
        // Maximise: the search minimises the negated value; a non-finite
        // value (an infinite layer slope) is capped so NLopt stays finite.
        const double v = std::isfinite(p.value) ? p.value : 1e300;
        return Evaluation{-v, -v, {}};
      },
      replay, time_offset);
  r.worst = Score(Decode(r.search.best_x));
  return r;
}

}  // namespace asmc::tuning
