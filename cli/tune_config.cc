#include "cli/tune_config.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "cli/errors.h"
#include "cli/file_io.h"

namespace asmc::app {
namespace {

using Schema = ConfigSchema<TuneConfig>;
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

void AddVariable(Schema& s, const std::string& name, std::array<Bound, 2> tuning::TuningSpace::*member) {
  auto set = [member, name](TuneConfig& c, const YAML::Node& n, int ch) {
    bool from_scenario = false;
    const Bound b = ToBound(n, &from_scenario);
    for (int i = 0; i < 2; ++i) {
      if (ch >= 0 && i != ch) continue;
      (c.options.space.*member)[i] = b;
      const std::string key = name + std::to_string(i + 1);
      if (from_scenario)
        c.fixed_from_scenario.insert(key);
      else
        c.fixed_from_scenario.erase(key);
    }
  };
  s.Add("variables." + name, [set](TuneConfig& c, const YAML::Node& n) { set(c, n, -1); });
  s.Add("variables." + name + "1", [set](TuneConfig& c, const YAML::Node& n) { set(c, n, 0); });
  s.Add("variables." + name + "2", [set](TuneConfig& c, const YAML::Node& n) { set(c, n, 1); });
}

double ToLimit(const YAML::Node& n) {
  if (n.IsNull() || (n.IsScalar() && n.Scalar() == "none")) return std::numeric_limits<double>::infinity();
  const double v = ToFiniteNumber(n);
  if (!(v > 0.0)) throw ValueError("must be a number > 0, or none " + Got(n));
  return v;
}

Schema BuildSchema() {
  Schema s;
  AddVariable(s, "lambda", &tuning::TuningSpace::lambda);
  AddVariable(s, "gamma", &tuning::TuningSpace::gamma);
  AddVariable(s, "epsilon", &tuning::TuningSpace::epsilon);
  AddVariable(s, "k_min", &tuning::TuningSpace::k_min);
  AddVariable(s, "k_max", &tuning::TuningSpace::k_max);
  AddVariable(s, "k_init", &tuning::TuningSpace::k_init);
  s.Add("variables.width", [](TuneConfig& c, const YAML::Node& n) {
    bool from_scenario = false;
    c.options.space.width = ToBound(n, &from_scenario);
    if (from_scenario)
      c.fixed_from_scenario.insert("width");
    else
      c.fixed_from_scenario.erase("width");
  });
  s.Add("variables.shared_epsilon",
        [](TuneConfig& c, const YAML::Node& n) { c.options.space.shared_epsilon = ToBool(n); });
  s.Add("variables.gain_gap",
        [](TuneConfig& c, const YAML::Node& n) { c.options.space.gain_gap = ToFiniteNumber(n); });
  s.Add("switching", [](TuneConfig& c, const YAML::Node& n) {
    if (!ParseSwitching(ToText(n), &c.options.space.switching))
      throw ValueError("must be one of sign, sat, tanh " + Got(n));
  });
  s.Add("controller_type", [](TuneConfig& c, const YAML::Node& n) {
    ControllerType t;
    if (!ParseControllerType(ToText(n), &t) || t == ControllerType::kSmc)
      throw ValueError("must be asmc or asmc-projected " + Got(n));
    c.options.space.type = t;
  });
  s.Add("objective.aggregate", [](TuneConfig& c, const YAML::Node& n) {
    try {
      c.options.objective = tuning::ParseObjectiveSpec(ToText(n), c.options.objective);
    } catch (const std::invalid_argument& e) {
      throw ValueError(e.what());
    }
  });
  for (int j = 0; j < tuning::kMetricCount; ++j) {
    s.Add(std::string("objective.weights.") + tuning::kMetrics[j].name,
          [j](TuneConfig& c, const YAML::Node& n) {
            const double w = ToFiniteNumber(n);
            if (w < 0.0) throw ValueError("must be a number >= 0 " + Got(n));
            c.options.objective.weights[j] = w;
          });
  }
  s.Add("objective.divergence_penalty", [](TuneConfig& c, const YAML::Node& n) {
    c.options.objective.divergence_penalty = ToFiniteNumber(n);
  });
  // A limit on the worst member of every metric (constraints.METRIC_max),
  // the convergence time also under its older name.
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
  s.Add("constraints.no_failures",
        [](TuneConfig& c, const YAML::Node& n) { c.options.objective.no_failures = ToBool(n); });
  s.Add("constraints.failure_margin", [](TuneConfig& c, const YAML::Node& n) {
    const double v = ToFiniteNumber(n);
    if (!(v > 0.0 && v <= 1.0)) throw ValueError("must be a number in (0, 1] " + Got(n));
    c.options.objective.failure_margin = v;
  });
  s.Add("long_horizon.duration", [](TuneConfig& c, const YAML::Node& n) {
    const double v = ToFiniteNumber(n);
    if (!(v >= 0.0 && v <= 1e5)) throw ValueError("must be a number of seconds in [0, 1e5] (0 = no check) " + Got(n));
    c.options.long_horizon.duration = v;
  });
  s.Add("long_horizon.members", [](TuneConfig& c, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 0 || v > 1000000) throw ValueError("must be a whole number in [0, 1000000] (0 = all) " + Got(n));
    c.options.long_horizon.members = static_cast<int>(v);
  });
  // Scenario keys the tuning problem sets (noise, delay, limits, the box):
  // applied on top of the scenario, under the flags' --set.
  s.Add("scenario", [](TuneConfig& c, const YAML::Node& n) {
    if (!n.IsMap()) throw ValueError("must be a map of scenario keys (docs/scenario.md) " + Got(n));
    c.scenario = YAML::Clone(n);
  });
  s.Add("constraints.penalty", [](TuneConfig& c, const YAML::Node& n) {
    c.options.objective.constraint_penalty = ToFiniteNumber(n);
  });
  s.Add("search.algorithm",
        [](TuneConfig& c, const YAML::Node& n) { c.options.search.algorithm = ToText(n); });
  s.Add("search.local_algorithm",
        [](TuneConfig& c, const YAML::Node& n) { c.options.search.local_algorithm = ToText(n); });
  s.Add("search.global_share",
        [](TuneConfig& c, const YAML::Node& n) { c.options.search.global_share = ToFiniteNumber(n); });
  s.Add("search.budget", [](TuneConfig& c, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 1 || v > 100000000) throw ValueError("must be a whole number of evaluations >= 1 " + Got(n));
    c.options.search.budget = static_cast<int>(v);
  });
  s.Add("search.max_time", [](TuneConfig& c, const YAML::Node& n) {
    const double v = ToFiniteNumber(n);
    if (v < 0.0) throw ValueError("must be a number of seconds >= 0 (0 = no limit) " + Got(n));
    c.options.search.max_time = v;
  });
  s.Add("search.seed", [](TuneConfig& c, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 0) throw ValueError("must be a whole number >= 0 " + Got(n));
    c.options.search.seed = static_cast<std::uint64_t>(v);
  });
  s.Add("ensemble.size", [](TuneConfig& c, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 0 || v > 1000000) throw ValueError("must be a whole number in [0, 1000000] " + Got(n));
    c.options.ensemble.size = static_cast<int>(v);
  });
  s.Add("ensemble.corners",
        [](TuneConfig& c, const YAML::Node& n) { c.options.ensemble.corners = ToBool(n); });
  s.Add("threads", [](TuneConfig& c, const YAML::Node& n) {
    const long v = ToInteger(n);
    if (v < 0 || v > 1024) throw ValueError("must be a whole number in [0, 1024] (0 = all cores) " + Got(n));
    c.options.threads = static_cast<int>(v);
  });
  return s;
}

}  // namespace

TuneConfig DefaultTuneConfig() {
  TuneConfig c;
  c.options.ensemble.size = 16;
  c.options.ensemble.corners = false;
  c.options.search.budget = 600;
  return c;
}

const ConfigSchema<TuneConfig>& TuneConfigSchema() {
  static const Schema schema = BuildSchema();
  return schema;
}

void ApplyTuneConfigFile(const std::string& path, TuneConfig& config, Provenance& provenance) {
  const std::string text = ReadTextFile(path, "tuning config");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                     ": YAML syntax error: " + e.msg);
  }
  TuneConfigSchema().ApplyDocument(config, root, path, provenance);
}

void ResolveFixedFromScenario(TuneConfig& config, const ControllerConfig& sc) {
  auto& sp = config.options.space;
  for (const std::string& key : config.fixed_from_scenario) {
    if (key == "width") {
      sp.width = Bound::Fixed(sc.width);
      continue;
    }
    const int ch = key.back() - '1';
    const std::string base = key.substr(0, key.size() - 1);
    double v = 0.0;
    std::array<Bound, 2>* target = nullptr;
    if (base == "lambda") v = sc.lambda[ch], target = &sp.lambda;
    if (base == "gamma") v = sc.gamma[ch], target = &sp.gamma;
    if (base == "epsilon") v = sc.epsilon[ch], target = &sp.epsilon;
    if (base == "k_min") v = sc.k_min[ch], target = &sp.k_min;
    if (base == "k_max") v = sc.k_max[ch], target = &sp.k_max;
    if (base == "k_init") v = sc.k_init[ch], target = &sp.k_init;
    if (target) (*target)[ch] = Bound::Fixed(v);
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
  return {{"size", e.size},
          {"seed", e.seed},
          {"corners", e.corners},
          {"distribution", "uniform box; friction drawn per wheel"},
          {"m_c", range(e.box.m_c)},
          {"I_zzc", range(e.box.I_zzc)},
          {"I_yy", range(e.box.I_yy)},
          {"F_v", range(e.box.F_v)},
          {"F_s", range(e.box.F_s)}};
}

namespace {

nlohmann::json PlatformToJson(const PlatformParams& p) {
  return {{"r", p.r},
          {"b", p.b},
          {"d", p.d},
          {"m_c", p.m_c},
          {"m_w", p.m_w},
          {"I_zzc", p.I_zzc},
          {"I_zzw", p.I_zzw},
          {"I_yy", p.I_yy},
          {"a", p.a},
          {"F_v", p.F_v},
          {"F_s", p.F_s},
          {"tau_offset", p.tau_offset},
          {"coulomb_width", p.coulomb_width},
          {"base_inertia", p.has_base_inertia ? nlohmann::json{p.base_h11, p.base_h12, p.base_mca}
                                              : nlohmann::json(nullptr)}};
}

}  // namespace

nlohmann::json ScenarioToJson(const Scenario& s) {
  nlohmann::json j;
  j["name"] = s.name;
  j["plant"] = PlatformToJson(s.plant);
  j["nominal"] = PlatformToJson(s.nominal);
  const auto& c = s.controller;
  j["controller"] = {{"type", ToString(c.type)},
                     {"lambda", c.lambda},
                     {"gamma", c.gamma},
                     {"epsilon", c.epsilon},
                     {"k_init", c.k_init},
                     {"k_min", c.k_min},
                     {"k_max", c.k_max},
                     {"k", c.k},
                     {"switching", ToString(c.switching)},
                     {"width", c.width},
                     {"friction_compensation", c.friction_compensation}};
  const auto& t = s.trajectory;
  j["trajectory"] = {{"type", ToString(t.type)},         {"amplitude", t.shape.amplitude},
                     {"period", t.shape.period},         {"center", {t.shape.center[0], t.shape.center[1]}},
                     {"start_time", t.shape.start_time}, {"waypoints", {t.t, t.x, t.y}}};
  const auto& sim = s.simulation;
  j["simulation"] = {{"duration", sim.duration},
                     {"control_period", sim.control_period},
                     {"substeps", sim.substeps},
                     {"torque_limit", std::isfinite(sim.torque_limit) ? nlohmann::json(sim.torque_limit)
                                                                      : nlohmann::json("none")},
                     {"delay", sim.delay},
                     {"divergence_bound", sim.divergence_bound},
                     {"speed_bound", sim.speed_bound},
                     {"noise",
                      {{"seed", sim.noise.seed},
                       {"position", sim.noise.position},
                       {"heading", sim.noise.heading},
                       {"wheel_angle", sim.noise.wheel_angle},
                       {"wheel_speed", sim.noise.wheel_speed}}}};
  j["initial"] = {{"x", s.initial.x},
                  {"y", s.initial.y},
                  {"phi", s.initial.phi},
                  {"omega", {s.initial.omega[0], s.initial.omega[1]}}};
  j["metrics"] = {{"convergence_tolerance", s.metrics.convergence_tolerance},
                  {"reaching_tolerance", s.metrics.reaching_tolerance}};
  j["ensemble"] = EnsembleToJson(s.ensemble);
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
                                        double tail_tolerance, double torque_limit,
                                        const std::vector<std::string>& limits) {
  tuning::FailureCriteria criteria;
  if (!recorded.is_null() && recorded.contains("criteria"))
    criteria = CriteriaFromJson(recorded["criteria"], gains_path + ": conditions");
  const double none = std::numeric_limits<double>::infinity();
  if (tail_tolerance >= 0.0) {
    if (!(std::isfinite(tail_tolerance) && tail_tolerance > 0.0))
      throw InputError("--tail-tolerance: must be a finite number > 0");
    criteria.max[tuning::kTailMax] = tail_tolerance;
  }
  const int peak = tuning::MetricIndex("torque_peak");
  if (torque_limit > 0.0) criteria.max[peak] = torque_limit;
  if (torque_limit == 0.0) criteria.max[peak] = none;
  if (torque_limit < 0.0 && torque_limit != -1.0) throw InputError("--torque-limit: must be > 0 (or 0 for none)");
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
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(x) || !(x > 0.0))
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
  auto pair = [&](const std::array<Bound, 2>& b) {
    return nlohmann::json::array({bound(b[0]), bound(b[1])});
  };
  const auto& sp = o.space;
  nlohmann::json j;
  j["variables"] = {{"lambda", pair(sp.lambda)},   {"gamma", pair(sp.gamma)},
                    {"epsilon", pair(sp.epsilon)}, {"k_min", pair(sp.k_min)},
                    {"k_max", pair(sp.k_max)},     {"k_init", pair(sp.k_init)},
                    {"width", bound(sp.width)},    {"shared_epsilon", sp.shared_epsilon},
                    {"gain_gap", sp.gain_gap}};
  j["switching"] = ToString(sp.switching);
  j["controller_type"] = ToString(sp.type);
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
  j["ensemble"] = EnsembleToJson(o.ensemble);
  return j;
}

std::string Fingerprint(const nlohmann::json& j) {
  const std::string text = j.dump();
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace asmc::app
