#include "cli/gains_io.h"

#include <cmath>

#include "cli/errors.h"
#include "cli/file_io.h"

namespace asmc::app {

GainSet GainsOf(const ControllerConfig& c) {
  GainSet g;
  g.lambda = c.lambda;
  g.gamma = c.gamma;
  g.epsilon = c.epsilon;
  g.k_min = c.k_min;
  g.k_max = c.k_max;
  g.k_init = c.k_init;
  g.switching = c.switching;
  g.width = c.width;
  return g;
}

void ApplyGains(const GainSet& g, ControllerConfig& c) {
  c.lambda = g.lambda;
  c.gamma = g.gamma;
  c.epsilon = g.epsilon;
  c.k_min = g.k_min;
  c.k_max = g.k_max;
  c.k_init = g.k_init;
  c.switching = g.switching;
  c.width = g.width;
}

nlohmann::json GainsToJson(const GainSet& g) {
  nlohmann::json j;
  j["lambda"] = g.lambda;
  j["gamma"] = g.gamma;
  j["epsilon"] = g.epsilon;
  j["k_min"] = g.k_min;
  j["k_max"] = g.k_max;
  j["k_init"] = g.k_init;
  j["switching"] = ToString(g.switching);
  j["width"] = g.width;
  return j;
}

GainSet GainsFromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw MakeInputError(source, "a gain set must be a JSON object");
  for (const char* key : kGainKeys)
    if (!j.contains(key))
      throw MakeInputError(
          source,
          std::string(key) +
              ": missing (a gain set needs lambda, gamma, epsilon, k_min, k_max, k_init, switching, width)");
  auto pair = [&](const char* key) {
    const auto& v = j.at(key);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      throw MakeInputError(source, std::string(key) + ": must be an array of 2 numbers");
    std::array<double, 2> out{v[0].get<double>(), v[1].get<double>()};
    if (!std::isfinite(out[0]) || !std::isfinite(out[1]))
      throw MakeInputError(source, std::string(key) + ": must be finite numbers");
    return out;
  };
  GainSet g;
  g.lambda = pair("lambda");
  g.gamma = pair("gamma");
  g.epsilon = pair("epsilon");
  g.k_min = pair("k_min");
  g.k_max = pair("k_max");
  g.k_init = pair("k_init");
  const auto& sw = j.at("switching");
  if (!sw.is_string() || !ParseSwitching(sw.get<std::string>(), &g.switching))
    throw MakeInputError(source, "switching: must be one of \"sign\", \"sat\", \"tanh\"");
  const auto& w = j.at("width");
  if (!w.is_number() || !std::isfinite(w.get<double>()))
    throw MakeInputError(source, "width: must be a finite number");
  g.width = w.get<double>();
  ControllerConfig probe;
  ApplyGains(g, probe);
  if (std::string msg = probe.Validate(); !msg.empty()) throw MakeInputError(source, msg);
  return g;
}

GainsFile ReadGainsFile(const std::string& path) {
  const std::string text = ReadTextFile(path, "gain file");
  GainsFile f;
  try {
    f.document = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw MakeInputError(path, std::string("JSON syntax error: ") + e.what());
  }
  f.gains = GainsFromJson(f.document, path);
  if (f.HasConditions()) {
    const auto& c = f.conditions();
    if (!c.is_object() || c.value("format", "") != kConditionsFormat || !c.contains("scenario") ||
        !c["scenario"].is_object())
      throw MakeInputError(path, std::string("conditions: not recorded conditions (format '") + kConditionsFormat +
                                     "' with a scenario map expected)");
  }
  return f;
}

const nlohmann::json& GainsFile::conditions() const {
  static const nlohmann::json none;
  const auto it = document.find("conditions");
  return it == document.end() ? none : *it;
}

GainSet ReadGains(const std::string& path) { return ReadGainsFile(path).gains; }

}  // namespace asmc::app
