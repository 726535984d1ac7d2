#include "app/tune_config.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "app/errors.h"
#include "app/file_io.h"
#include "core/plant_registry.h"
#include "core/wire.h"
#include "core/format.h"

namespace asmc::app {
namespace {

using TuneKeys = ConfigSchema<TuneConfig>;
using tuning::Bound;

/// A variable value: [lo, hi] (a range), a number (fixed), or "scenario".
Bound ToBound(const YAML::Node& n, bool* from_scenario) {
  *from_scenario = false;
  if (n.IsScalar() && n.Scalar() == "scenario") {
    *from_scenario = true;
    return Bound::Fixed(0.0);
  }
  if (n.IsScalar()) return Bound::Fixed(ToFiniteNumber(n));
  if (n.IsSequence() && n.size() == 2) return Bound::Range(ToFiniteNumber(n[0]), ToFiniteNumber(n[1]));
  throw ValueError(
      "must be [low, high] (a range), a number (fixed) or 'scenario' (fixed at the scenario's value) " +
      Got(n));
}

/// The variable of a parameter by name: NAME (both channels), NAME1, NAME2.
void AddVariable(TuneKeys& s, const std::string& name, bool per_channel) {
  auto set = [name, per_channel](TuneConfig& c, const YAML::Node& n, int ch) {
    bool from_scenario = false;
    const Bound b = ToBound(n, &from_scenario);
    c.options.space.Set(name, ch, b);  // the other channel keeps its own
    for (int i = 0; i < 2; ++i) {
      if (ch >= 0 && i != ch) continue;
      const std::string key = per_channel ? name + std::to_string(i + 1) : name;
      if (from_scenario)
        c.fixed_from_scenario.insert(key);
      else
        c.fixed_from_scenario.erase(key);
    }
  };
  s.Add("variables." + name, [set](TuneConfig& c, const YAML::Node& n) { set(c, n, -1); });
  if (!per_channel) return;
  s.Add("variables." + name + "1", [set](TuneConfig& c, const YAML::Node& n) { set(c, n, 0); });
  s.Add("variables." + name + "2", [set](TuneConfig& c, const YAML::Node& n) { set(c, n, 1); });
  s.Add("variables.shared_" + name, [name](TuneConfig& c, const YAML::Node& n) {
    if (ToBool(n))
      c.options.space.shared.insert(name);
    else
      c.options.space.shared.erase(name);
  });
}

double ToLimit(const YAML::Node& n) {
  if (n.IsNull() || (n.IsScalar() && n.Scalar() == "none")) return std::numeric_limits<double>::infinity();
  const double v = ToFiniteNumber(n);
  if (!(v > 0.0)) throw ValueError("must be a number > 0, or none " + Got(n));
  return v;
}

TuneKeys BuildTuneKeys() {
  TuneKeys s;
  // Every parameter of the surface and of every law, from the declarations.
  s.Document({"variables.PARAM", "variables.PARAM1", "variables.PARAM2"},
             "the search range of a parameter of the law tuned (its `controller.*` keys, docs/scenario.md: "
             "`lambda`, `gamma`, `epsilon`, `k_min`, `k_max`, `k_init`, `k`, `alpha`, `beta`, ...), both "
             "channels or one: `[lo, hi]`, a number (fixed) or `scenario` (fixed at the scenario's value); "
             "`k_init` is free in `[K_min, K_max]` unless fixed",
             "per law: `lambda` [0.2, 5] 1/s, `gamma` [0, 50] 1/m, `epsilon` [0.002, 0.1] m/s, `k_min` [1, "
             "40] and `k_max` [2, 80] m/s^2, `k_init` free");
  s.Document({"variables.shared_PARAM"},
             "one value for both channels of the parameter",
             "false");
  s.Document({"variables.width"},
             "the boundary layer's range (`sat` and `tanh` only) [m/s]",
             "[0.005, 0.5]");
  AddVariable(s, "lambda", true);
  AddVariable(s, "width", false);
  Laws::ForEach([&s](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    for (const auto& p : L::kParameters) AddVariable(s, p.name, true);
  });
  s.Document({"variables.gain_gap"}, "least `K_max - K_min` [m/s^2]");
  s.Add("variables.gain_gap",
        [](TuneConfig& c, const YAML::Node& n) { c.options.space.gain_gap = ToFiniteNumber(n); });
  s.Document({"switching"}, "`sign`, `sat`, `tanh`");
  s.Add("switching", [](TuneConfig& c, const YAML::Node& n) {
    if (!ParseSwitching(ToText(n), &c.options.space.switching))
      throw ValueError("must be one of " + SwitchingNameList() + " " + Got(n));
  });
  s.Document({"controller_type"}, "the law tuned: " + LawNameList());
  s.Add("controller_type", [](TuneConfig& c, const YAML::Node& n) {
    const std::string t = ToText(n);
    if (!IsLawName(t)) throw ValueError("must be one of " + LawNameList() + " " + Got(n));
    c.options.space.type = t;
  });
  s.Document({"nested"},
             "a law that contains another is tuned after it, from its optimum as well (\"Choosing the "
             "law\"); `--nested` / `--no-nested` win");
  AddBool(s, "nested", [](auto& c) -> auto& { return c.nested; });
  s.Document({"objective.aggregate"},
             "`mean`, `cvar:ALPHA`, `quantile:Q`, `worst` (and optional `,metric=weight` terms)");
  s.Add(
      "objective.aggregate",
      [](TuneConfig& c, const YAML::Node& n) {
        try {
          c.options.objective = tuning::ParseObjectiveSpec(ToText(n), c.options.objective);
        } catch (const std::invalid_argument& e) {
          throw ValueError(e.what());
        }
      },
      [](const TuneConfig& c) { return nlohmann::json(c.options.objective.Text()); });
  s.Document({"objective.weights.METRIC"},
             "the weight of a metric (the table of \"Objective\")",
             "see \"Objective\"");
  for (int j = 0; j < tuning::kMetricCount; ++j)
    AddNumber(s, std::string("objective.weights.") + tuning::kMetrics[j].name,
              [j](auto& c) -> auto& { return c.options.objective.weights[static_cast<std::size_t>(j)]; }, 0.0,
              std::numeric_limits<double>::infinity());
  s.Document({"objective.divergence_penalty"}, "cost of a diverged member");
  AddNumber(s, "objective.divergence_penalty", [](auto& c) -> auto& { return c.options.objective.divergence_penalty; });
  // A limit on the worst member of every metric (constraints.METRIC_max),
  // the convergence time also under its name of earlier files
  // (convergence_time_max).
  s.Document({"criteria.METRIC"},
             "a member fails above this value of the metric, or `none`",
             "`tail_max: 0.01`, `chattering: 10000`, `gain_at_max: 0.05`");
  s.Document({"constraints.METRIC_max"},
             "the worst member's value of a metric, or `none` (`torque_peak_max` [N m], `convergence_max` "
             "[s], ...)",
             "none");
  for (int j = 0; j < tuning::kMetricCount; ++j) {
    const std::string name = tuning::kMetrics[j].name;
    for (const std::string& key : {name + "_max", name == "convergence" ? std::string("convergence_time_max") : ""}) {
      if (key.empty()) continue;
      s.Add("constraints." + key,
            [j](TuneConfig& c, const YAML::Node& n) { c.options.objective.SetWorstLimit(j, ToLimit(n)); });
    }
    s.Add("criteria." + name,
          [j](TuneConfig& c, const YAML::Node& n) { c.options.objective.criteria.max[j] = ToLimit(n); });
  }
  s.Document({"constraints.no_failures"}, "no tuning member fails the criteria");
  s.Document({"constraints.failure_margin"},
             "with `no_failures`: every limited value below this share of its limit");
  s.Document({"constraints.penalty"},
             "cost per unit of relative violation when the algorithm takes no constraints");
  AddBool(s, "constraints.no_failures", [](auto& c) -> auto& { return c.options.objective.no_failures; });
  AddNumber(s, "constraints.failure_margin", [](auto& c) -> auto& { return c.options.objective.failure_margin; }, 0.0,
            1.0, true);
  s.Document({"long_horizon.duration", "long_horizon.members"},
             "after the search, the tuned set runs this long [s] (0: off) on this many tuning members (0 = "
             "all); `validate` runs it on every held-out member");
  AddNumber(s, "long_horizon.duration", [](auto& c) -> auto& { return c.options.long_horizon.duration; }, 0.0, 1e5);
  AddCount(s, "long_horizon.members", 0, 1000000, [](auto& c) -> auto& { return c.options.long_horizon.members; });
  // Scenario keys the tuning problem sets (noise, delay, limits, the box):
  // applied on top of the scenario, under the flags' --set.
  s.Document({"scenario"},
             "a map of scenario keys (docs/scenario.md) applied on top of the scenario, before `--set`: "
             "noise, delay, torque limit, control periods, the box",
             "none");
  s.Add("scenario", [](TuneConfig& c, const YAML::Node& n) {
    if (!n.IsMap()) throw ValueError("must be a map of scenario keys (docs/scenario.md) " + Got(n));
    c.scenario = YAML::Clone(n);
  });
  AddNumber(s, "constraints.penalty", [](auto& c) -> auto& { return c.options.objective.constraint_penalty; });
  AddSearchKeys(
      s, [](auto& c) -> auto& { return c.options.search; },
      "evaluations and wall time [s] (0 = none) of each search job (a nested job runs two, `--controller "
      "auto` one per law), and the seed of the search and of the tuning members");
  s.Document({"ensemble.size", "ensemble.corners"}, "random tuning members, and the 32 box corners added");
  AddCount(s, "ensemble.size", 1, static_cast<long>(kMaxMembers), [](auto& c) -> auto& { return c.options.members; });
  AddBool(s, "ensemble.corners", [](auto& c) -> auto& { return c.options.corners; });
  s.Document({"threads"}, "0 = all cores");
  AddCount(s, "threads", 0, static_cast<long>(kMaxThreads), [](auto& c) -> auto& { return c.options.threads; });
  s.Document({"recommendation.members", "recommendation.seed"},
             "`--controller auto`: the held-out members every tuned set is scored on before a law is "
             "recommended, and their seed (\"Choosing the law\")",
             "200, 5001");
  s.Document({"recommendation.level", "recommendation.margin"},
             "`--controller auto`: a law is passed over only for one lower by `margin` (a share of its "
             "objective) with a Holm-adjusted one-sided Wilcoxon signed-rank p below `level`",
             "0.05, 0.02");
  s.Document({"recommendation.resamples"},
             "`--controller auto`: resamples of the paired bootstrap interval (95 %)",
             "2000");
  AddCount(s, "recommendation.members", 10, 1000000, [](auto& c) -> auto& { return c.recommend.members; });
  AddSeed(s, "recommendation.seed", [](auto& c) -> auto& { return c.recommend.seed; });
  AddNumber(s, "recommendation.level", [](auto& c) -> auto& { return c.recommend.level; }, 0.0, 0.5, true);
  AddNumber(s, "recommendation.margin", [](auto& c) -> auto& { return c.recommend.margin; }, 0.0, 0.5);
  AddCount(s, "recommendation.resamples", 100, 1000000, [](auto& c) -> auto& { return c.recommend.resamples; });
  return s;
}

using StressKeys = ConfigSchema<tuning::StressOptions>;

StressKeys BuildStressKeys() {
  StressKeys s;
  s.Document({"target"},
             "what the adversary maximises: `objective` (the member cost) or `margin` (the failure margin)");
  AddChoice(s, "target", tuning::kStressTargetNames, [](auto& o) -> auto& { return o.target; });
  AddSearchKeys(
      s, [](auto& o) -> auto& { return o.search; },
      "evaluations and wall time [s] (0 = none) of the search, and its seed");
  s.Document({"noise_seeds"}, "noise seeds the search picks from");
  s.Document({"sampled.size", "sampled.seed"},
             "members sampled from the box for the comparison, and their seed");
  s.Document({"threads"}, "0 = all cores");
  AddCount(s, "noise_seeds", 1, 1000000000, [](auto& o) -> auto& { return o.noise_seeds; });
  AddCount(s, "sampled.size", 1, 1000000, [](auto& o) -> auto& { return o.sampled; });
  AddSeed(s, "sampled.seed", [](auto& o) -> auto& { return o.sampled_seed; });
  AddCount(s, "threads", 0, static_cast<long>(kMaxThreads), [](auto& o) -> auto& { return o.threads; });
  return s;
}

}  // namespace

TuneConfig DefaultTuneConfig() { return TuneConfig{}; }

std::vector<OptionRow> SearchRows() {
  return {{"--algorithm", "NLopt algorithm name, RANDOM, or default (GN_CRS2_LM then LN_BOBYQA)",
           Key{"search.algorithm"}},
          {"--budget", "evaluations of each search (tune --controller auto and nesting search each law with it)",
           Key{"search.budget"}, Whole(1, 100000000)},
          {"--max-time", "wall-time budget in seconds (0 = none)", Key{"search.max_time"}},
          SeedRow(Key{"search.seed"}, "of the search (and of tune's ensemble)"),
          ThreadsRow(Key{"threads"})};
}

const ConfigSchema<tuning::StressOptions>& StressConfigSchema() {
  static const StressKeys schema = BuildStressKeys();
  return schema;
}

const ConfigSchema<TuneConfig>& TuneConfigSchema() {
  static const TuneKeys schema = BuildTuneKeys();
  return schema;
}

void ApplyTuneConfigFile(const std::string& path, TuneConfig& config, Provenance& provenance) {
  const std::string text = ReadTextFile(path, "tuning config");
  const YAML::Node root = ParseYaml(text, path);
  TuneConfigSchema().ApplyDocument(config, root, path, provenance);
}

void ResolveFixedFromScenario(TuneConfig& config, const ControllerConfig& scenario_controller) {
  auto& sp = config.options.space;
  // The scenario's values of the law being tuned.
  ControllerConfig sc = scenario_controller;
  sc.type = sp.type;
  for (const std::string& key : config.fixed_from_scenario) {
    const bool channel = !key.empty() && (key.back() == '1' || key.back() == '2') && key != "width";
    const std::string name = channel ? key.substr(0, key.size() - 1) : key;
    const int ch = channel ? key.back() - '1' : -1;
    for (int i = 0; i < 2; ++i) {
      if (ch >= 0 && i != ch) continue;
      double v = 0.0;
      if (ControllerParameter(sc, name, i, &v)) sp.Set(name, i, Bound::Fixed(v));
    }
  }
}

nlohmann::json EnsembleToJson(const EnsembleSpec& e) {
  auto range = [](const Range& r) { return nlohmann::json::array({r.lo, r.hi}); };
  if (e.gaussian.Enabled())
    return {{"size", e.size},
            {"seed", e.seed},
            {"distribution", "gaussian: identified estimate and covariance (non-physical draws redrawn)"},
            {"source", e.gaussian.source},
            {"names", e.gaussian.names},
            {"mean", e.gaussian.mean},
            {"covariance", e.gaussian.covariance}};
  nlohmann::json j = {{"size", e.size},
                      {"seed", e.seed},
                      {"corners", e.corners},
                      {"distribution", "uniform box; per-wheel parameters drawn per wheel"}};
  for (const auto& [p, r] : e.box.Ordered()) j[p->key] = range(r);
  if (e.DrawsControlPeriod()) j["control_period"] = range(e.control_period);
  return j;
}

nlohmann::json CriteriaToJson(const tuning::FailureCriteria& c) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < tuning::kMetricCount; ++k)
    if (c.Limited(k)) j[tuning::kMetrics[k].name] = c.max[k];
  return j;
}

tuning::FailureCriteria CriteriaFromJson(const nlohmann::json& j, const std::string& source) {
  tuning::FailureCriteria c;
  c.max.fill(std::numeric_limits<double>::infinity());
  if (!j.is_object()) throw MakeInputError(source, "criteria: must be a map of metric: limit");
  for (const auto& [name, v] : j.items()) {
    const int k = tuning::MetricIndex(name);
    if (k < 0)
      throw MakeInputError(source, "criteria." + name + ": unknown metric (one of " + tuning::MetricNameList() + ")");
    if (!v.is_number() || !(v.get<double>() > 0.0))
      throw MakeInputError(source, "criteria." + name + ": must be a number > 0");
    c.max[k] = v.get<double>();
  }
  return c;
}

tuning::ObjectiveSpec ResolveObjective(const GainsFile& gains, const std::string& flag) {
  if (!flag.empty()) {
    try {
      return tuning::ParseObjectiveSpec(flag);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--objective: ") + e.what());
    }
  }
  const nlohmann::json& meta = gains.document;
  if (meta.contains("objective") && meta["objective"].is_object() && meta["objective"].contains("spec") &&
      meta["objective"]["spec"].is_string()) {
    try {
      return tuning::ParseObjectiveSpec(meta["objective"]["spec"].get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("gain file: objective.spec: ") + e.what());
    }
  }
  return tuning::ObjectiveSpec{};
}

tuning::FailureCriteria ResolveCriteria(const nlohmann::json& recorded, const std::string& gains_path,
                                        std::optional<double> tail_tolerance, std::optional<double> torque_limit,
                                        const std::vector<std::string>& limits) {
  tuning::FailureCriteria criteria;
  if (!recorded.is_null() && recorded.contains("criteria"))
    criteria = CriteriaFromJson(recorded["criteria"], gains_path + ": conditions");
  const double none = std::numeric_limits<double>::infinity();
  // The flags' ranges are their option rows' (cli/main.cc).
  if (tail_tolerance) criteria.max[tuning::kTailMax] = *tail_tolerance;
  if (torque_limit) criteria.max[tuning::MetricIndex("torque_peak")] = *torque_limit > 0.0 ? *torque_limit : none;
  for (const std::string& limit : limits) {
    const std::size_t eq = limit.find('=');
    if (eq == std::string::npos) throw InputError("--limit: expected METRIC=MAX or METRIC=none (got '" + limit + "')");
    const int k = tuning::MetricIndex(limit.substr(0, eq));
    if (k < 0)
      throw InputError("--limit: unknown metric '" + limit.substr(0, eq) + "' (one of " + tuning::MetricNameList() +
                       ")");
    const std::string v = limit.substr(eq + 1);
    if (v == "none") {
      criteria.max[k] = none;
      continue;
    }
    double x = 0.0;
    if (!ParseFiniteNumber(v, &x) || !(x > 0.0))
      throw InputError("--limit " + limit + ": the limit must be a number > 0, or none");
    criteria.max[k] = x;
  }
  if (std::string m = criteria.Validate(); !m.empty()) throw InputError("--limit: " + m);
  return criteria;
}

nlohmann::json TuneOptionsToJson(const tuning::TuneOptions& o) {
  auto bound = [](const Bound& b) {
    return b.fixed ? nlohmann::json{{"fixed", b.value}} : nlohmann::json{{"range", {b.lo, b.hi}}};
  };
  const auto& sp = o.space;
  nlohmann::json vars = nlohmann::json::object();
  for (const auto& p : tuning::SpaceParameters(sp.type, sp.switching)) {
    if (p.per_channel)
      vars[p.name] = nlohmann::json::array({bound(sp.At(p.name, 0)), bound(sp.At(p.name, 1))});
    else
      vars[p.name] = bound(sp.At(p.name, 0));
  }
  nlohmann::json j;
  j["variables"] = vars;
  j["variables_shared"] = sp.shared;
  j["gain_gap"] = sp.gain_gap;
  j["switching"] = ToString(sp.switching);
  j["controller_type"] = sp.type;
  j["objective"] = {{"spec", o.objective.Text()},
                    {"divergence_penalty", o.objective.divergence_penalty},
                    {"limits", o.objective.LimitTexts()},
                    {"constraint_penalty", o.objective.constraint_penalty}};
  j["criteria"] = CriteriaToJson(o.objective.criteria);
  j["long_horizon"] = {{"duration", o.long_horizon.duration}, {"members", o.long_horizon.members}};
  j["search"] = {{"algorithm", o.search.algorithm},
                 {"local_algorithm", o.search.local_algorithm},
                 {"global_share", o.search.global_share},
                 {"budget", o.search.budget},
                 {"seed", o.search.seed}};  // max_time changes no evaluation, so it is not part of the job
  j["ensemble"] = {{"size", o.members}, {"corners", o.corners}};
  return j;
}

std::string Fingerprint(const nlohmann::json& j) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(wire::Fingerprint(j.dump())));
  return buf;
}

}  // namespace asmc::app
