#pragma once
/// Reading scenarios: the built-in ones (embedded copies of scenarios/*.yaml),
/// YAML files, `--set key=value` overrides and `--gains FILE.json`.
/// Key names and defaults: docs/scenario.md.

#include <string>
#include <vector>

#include "cli/config_schema.h"
#include "core/scenario.h"

namespace asmc::app {

struct LoadedScenario {
  Scenario scenario;
  std::string source;  ///< file path, or "builtin:NAME"
  Provenance provenance;
};

struct ScenarioRequest {
  std::string scenario = "paper-infinity";  ///< built-in name or YAML path
  std::vector<std::string> sets;            ///< "key=value", applied last
  std::string gains_file;                   ///< optional gain-set JSON
  /// Optional identified params.json as the true plant; its estimate and
  /// covariance also become the ensemble that tuning and validation draw.
  std::string plant_file;
  std::string nominal_file;  ///< optional identified params.json as the controller's model
};

/// Loads, overrides, validates. Throws InputError with one line naming the
/// file (or --set), the key and what is allowed.
LoadedScenario LoadScenario(const ScenarioRequest& request);

const ConfigSchema<Scenario>& ScenarioSchema();
std::vector<std::string> BuiltinScenarioNames();
/// The embedded YAML text of a built-in scenario, or empty when unknown.
std::string BuiltinScenarioText(const std::string& name);

/// Reads `t,x,y` waypoints; throws InputError naming the file and line.
void LoadWaypoints(const std::string& path, TrajectoryConfig& config);

}  // namespace asmc::app
