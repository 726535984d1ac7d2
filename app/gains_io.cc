#include "app/gains_io.h"

#include <algorithm>
#include <cmath>

#include "app/config_schema.h"
#include "app/errors.h"
#include "app/file_io.h"

namespace asmc::app {
namespace {

/// The parameters of the law `type` names, as (name, values) pairs.
template <typename F>
void ForLawParameters(const std::string& type, F&& f) {
  Laws::ForEach([&](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    bool named = false;
    for (const char* n : L::kNames) named = named || type == n;
    if (named)
      for (const auto& p : L::kParameters)
        if (UsesParameter(p, type)) f(p.name);
  });
}

}  // namespace

std::vector<std::string> GainKeys(const std::string& type) {
  std::vector<std::string> keys = {"lambda"};
  ForLawParameters(type, [&](const char* name) { keys.push_back(name); });
  keys.push_back("switching");
  keys.push_back("width");
  return keys;
}

nlohmann::json GainsToJson(const ControllerConfig& c) {
  nlohmann::json j;
  j["controller_type"] = c.type;
  j["lambda"] = c.lambda;
  ForLawParameters(c.type, [&](const char* name) {
    std::array<double, 2> v{};
    for (int i = 0; i < 2; ++i) ControllerParameter(c, name, i, &v[static_cast<std::size_t>(i)]);
    j[name] = v;
  });
  j["switching"] = ToString(c.switching);
  j["width"] = c.width;
  return j;
}

void ApplyGainsJson(const nlohmann::json& j, const std::string& source, ControllerConfig& c) {
  if (!j.is_object()) throw MakeInputError(source, "a gain set must be a JSON object");
  ControllerConfig g = c;
  if (j.contains("controller_type")) {
    if (!j["controller_type"].is_string() || !IsLawName(j["controller_type"].get<std::string>()))
      throw MakeInputError(source, "controller_type: must be one of " + LawNameList());
    g.type = j["controller_type"].get<std::string>();
  } else {
    g.type = "asmc";  // gain files written before other laws existed
  }
  const std::vector<std::string> keys = GainKeys(g.type);
  // Beside the gains, a file holds what `tune` records with them.
  std::vector<std::string> known = keys;
  for (const char* k : {"controller_type",
                        "adversarial",
                        "algorithm",
                        "conditions",
                        "decision_variables",
                        "ensemble",
                        "evaluations",
                        "evaluations_per_second",
                        "findings",
                        "long_horizon_check",
                        "nested",
                        "objective",
                        "pareto",
                        "recommendation",
                        "replayed_evaluations",
                        "scenario",
                        "scenario_fingerprint",
                        "scenario_source",
                        "seed",
                        "simulated_steps_per_second",
                        "stop_reason",
                        "threads",
                        "tuning",
                        "tuning_members_failing",
                        "variables",
                        "version",
                        "wall_time_s"})
    known.emplace_back(k);
  for (const auto& item : j.items())
    if (std::find(known.begin(), known.end(), item.key()) == known.end())
      throw MakeInputError(source, "unknown key '" + item.key() + "' in the " + g.type +
                                       " gain set; did you mean '" + NearestKey(item.key(), known) + "'?");
  std::string listed;
  for (const auto& k : keys) listed += (listed.empty() ? "" : ", ") + k;
  for (const std::string& key : keys)
    if (!j.contains(key))
      throw MakeInputError(source, key + ": missing (a " + g.type + " gain set needs " + listed + ")");
  for (const std::string& key : keys) {
    if (key == "switching" || key == "width") continue;
    const auto& v = j.at(key);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      throw MakeInputError(source, key + ": must be an array of 2 numbers");
    for (int i = 0; i < 2; ++i) {
      const double x = v[static_cast<std::size_t>(i)].get<double>();
      if (!std::isfinite(x)) throw MakeInputError(source, key + ": must be finite numbers");
      SetControllerParameter(g, key, i, x);
    }
  }
  const auto& sw = j.at("switching");
  if (!sw.is_string() || !ParseSwitching(sw.get<std::string>(), &g.switching))
    throw MakeInputError(source,
                         "switching: must be one of " + SwitchingNameList() + " (got " + sw.dump() + ")");
  const auto& w = j.at("width");
  if (!w.is_number() || !std::isfinite(w.get<double>()))
    throw MakeInputError(source, "width: must be a finite number");
  g.width = w.get<double>();
  if (std::string msg = g.Validate(); !msg.empty()) throw MakeInputError(source, msg);
  c = g;
}

GainsFile ReadGainsFile(const std::string& path) {
  const std::string text = ReadTextFile(path, "gain file");
  GainsFile f;
  f.path = path;
  f.document = ParseJsonText(text, path);
  ControllerConfig probe;
  f.ApplyTo(probe);
  if (f.HasConditions()) {
    const auto& c = f.conditions();
    if (!c.is_object() || c.value("format", "") != kConditionsFormat || !c.contains("scenario") ||
        !c["scenario"].is_object())
      throw MakeInputError(path, std::string("conditions: not recorded conditions (format '") +
                                     kConditionsFormat + "' with a scenario map expected)");
  }
  return f;
}

const nlohmann::json& GainsFile::conditions() const {
  static const nlohmann::json none;
  const auto it = document.find("conditions");
  return it == document.end() ? none : *it;
}

std::vector<std::string> ComparedLaws(const GainsFile& gains) {
  std::vector<std::string> out;
  const nlohmann::json& doc = gains.document;
  if (!doc.is_object() || !doc.contains("recommendation") || !doc["recommendation"].contains("candidates"))
    return out;
  for (const auto& c : doc["recommendation"]["candidates"])
    if (c.is_object() && c.contains("law") && c["law"].is_string() && c.contains("gains")) out.push_back(c["law"]);
  return out;
}

void ApplyCandidateGains(const GainsFile& gains, const std::string& law, const std::string& what,
                         ControllerConfig& config) {
  const std::vector<std::string> laws = ComparedLaws(gains);
  if (laws.empty())
    throw MakeInputError(what, gains.path + " holds no comparison of laws (tune --controller auto writes one)");
  std::string have;
  for (const std::string& l : laws) have += (have.empty() ? "" : ", ") + l;
  for (const auto& c : gains.document["recommendation"]["candidates"]) {
    if (c.value("law", "") != law || !c.contains("gains")) continue;
    ApplyGainsJson(c["gains"], gains.path + " (candidate " + law + ")", config);
    return;
  }
  throw MakeInputError(what, "no law '" + law + "' in the comparison of " + gains.path + " (it has " + have + ")");
}

}  // namespace asmc::app
