#include "app/params_io.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/config_schema.h"
#include "app/errors.h"
#include "app/file_io.h"
#include "core/plant_registry.h"

namespace asmc::app {

void ApplyParamsFile(const std::string& path, PlatformParams& plant, GaussianUncertainty* gaussian,
                     RobotLimits* limits) {
  const nlohmann::json j = ParseJsonText(ReadTextFile(path, "parameter file"), path);
  if (!j.is_object() || j.value("format", "") != kParamsFormat)
    throw MakeInputError(path, std::string("not an identified-parameter file (format '") + kParamsFormat +
                                   "' expected, as asmc identify --out writes)");
  static const std::vector<std::string> kKnown = {
      "correlation", "coulomb_width", "covariance",      "data",       "derived",    "figures",
      "fit",         "format",        "identifiability", "method",     "parameters", "parametrisation",
      "prediction",  "validation",    "version",         "geometry",   "limits"};
  for (const auto& item : j.items())
    if (std::find(kKnown.begin(), kKnown.end(), item.key()) == kKnown.end())
      throw MakeInputError(path, "unknown key '" + item.key() + "'; did you mean '" + NearestKey(item.key(), kKnown) +
                                     "'?");
  try {
    const auto& geo = j.at("geometry");
    plant.r = geo.at("r").get<double>();
    plant.b = geo.at("b").get<double>();
    plant.SetCoulombWidth(j.at("coulomb_width").get<double>());
    const std::string mode = j.at("parametrisation").get<std::string>();
    if (mode != "base" && mode != "physical")
      throw MakeInputError(path, "parametrisation: must be one of base, physical (got '" + mode + "')");
    for (const auto& [name, entry] : j.at("parameters").items()) {
      // The other parametrisation's entries are start values, not estimates.
      if (const PlantParameter* p = FindPlantParameter(name))
        if (mode == "base" ? p->physical_inertia : p->base_inertia) continue;
      const double v = entry.at("value").get<double>();
      if (!std::isfinite(v)) throw MakeInputError(path, "parameters." + name + ".value: must be finite");
      if (!SetNamedParameter(plant, name, v))
        throw MakeInputError(path, "parameters." + name + ": unknown parameter");
    }
    if (std::string m = plant.Validate(); !m.empty())
      throw MakeInputError(path, "the identified plant is not physical: " + m);
    if (limits) {
      *limits = RobotLimits{};
      if (j.contains("limits")) {
        const auto& l = j.at("limits");
        for (const auto& [key, target] : {std::pair{"torque", &limits->torque}, std::pair{"speed", &limits->speed}})
          if (l.contains(key)) {
            *target = l.at(key).at("value").get<double>();
            if (!(std::isfinite(*target) && *target > 0.0))
              throw MakeInputError(path, std::string("limits.") + key + ".value: must be a number above 0");
          }
      }
    }
    if (gaussian) {
      *gaussian = GaussianUncertainty{};
      const auto& cov = j.at("covariance");
      if (!cov.is_null()) {
        gaussian->names = cov.at("names").get<std::vector<std::string>>();
        const auto rows = cov.at("matrix").get<std::vector<std::vector<double>>>();
        for (const auto& name : gaussian->names)
          gaussian->mean.push_back(j.at("parameters").at(name).at("value").get<double>());
        for (const auto& row : rows)
          gaussian->covariance.insert(gaussian->covariance.end(), row.begin(), row.end());
        gaussian->source = path;
        if (std::string m = gaussian->Validate(); !m.empty()) throw MakeInputError(path, "covariance: " + m);
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw MakeInputError(path, std::string("missing or malformed entry: ") + e.what());
  }
}

}  // namespace asmc::app
