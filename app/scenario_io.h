#pragma once
/// Reading scenarios: the built-in ones (embedded copies of scenarios/*.yaml),
/// YAML files, `--set key=value` overrides and `--gains FILE.json`.
/// Key names and defaults: docs/scenario.md.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "app/config_schema.h"
#include "app/fields.h"
#include "app/file_io.h"
#include "core/plant_registry.h"
#include "core/scenario.h"

namespace asmc::app {

struct LoadedScenario {
  Scenario scenario;
  std::string source;  ///< file path, or "builtin:NAME", or "GAINS (recorded conditions)"
  Provenance provenance;
  /// What the caller should tell the user: the conditions used, and every
  /// override applied to recorded conditions.
  std::vector<std::string> notes;
  /// The gain file's recorded conditions (null when it has none, or when
  /// --conditions scenario set them aside).
  nlohmann::json recorded;
};

/// A document of scenario keys applied after the scenario file and before
/// --set (the scenario section of a tuning config).
struct ScenarioLayer {
  YAML::Node document;
  std::string source;  ///< the file, for messages
  std::string shown;   ///< key prefix in messages ("scenario.")
};

struct ScenarioRequest {
  std::string scenario = "paper-infinity";  ///< built-in name or YAML path
  std::vector<std::string> sets;            ///< "key=value", applied last
  /// --engine: the plant engine (reduced, mujoco), applied after the sets;
  /// empty: the scenario's (or the recorded conditions').
  std::string engine;
  std::string gains_file;                   ///< optional gain-set JSON
  /// Optional identified params.json as the true plant; its estimate and
  /// covariance also become the ensemble that tuning and validation draw.
  std::string plant_file;
  /// With plant_file: the ensemble's standard deviations times this (its
  /// covariance times the square); none: as identified.
  std::optional<double> inflate;
  std::string nominal_file;  ///< optional identified params.json as the controller's model
  bool scenario_given = false;  ///< --scenario was on the command line
  /// "recorded": a gain file's recorded conditions are the scenario;
  /// "scenario": the scenario as named, the recorded conditions set aside.
  std::string conditions = "recorded";
  std::vector<ScenarioLayer> layers;
  /// Flags that stand for a scenario key (--loss for faults.loss, ...):
  /// flag -> {key, value}; a value given is applied after the sets, as the
  /// flag, with the key's own check.
  std::map<std::string, std::pair<std::string, std::string>> key_flags;
};

/// The options of a job on a scenario, as rows (app/fields.h): --scenario,
/// --conditions, --set, --plant, --inflate, --nominal, and --gains when
/// `with_gains`.
std::vector<OptionRow> ScenarioRows(ScenarioRequest& request, bool with_gains);

/// The real-time link's faults as flags (--loss, --jitter, --on-miss, ...),
/// each standing for its faults.* key (docs/deploy.md, "Faults in the
/// loop"): for plant-server and hil.
std::vector<OptionRow> FaultRows(ScenarioRequest& request);

/// The files a request names (the scenario file, unless it is a built-in
/// name; the gain, plant and nominal files), with their flags: what no
/// output of the command may replace.
std::vector<InputPath> ScenarioInputs(const ScenarioRequest& request);

/// Loads, overrides, validates. A gain file with recorded conditions
/// (asmc tune writes them) supplies the whole scenario unless --conditions
/// scenario; naming another --scenario then is a conflict. Throws InputError
/// with one line naming the file (or flag), the key and what is allowed.
LoadedScenario LoadScenario(const ScenarioRequest& request);

/// The scenario as a document of its keys (the schema's getters): what a
/// gain file records and LoadScenario reads back to the same scenario.
nlohmann::json ScenarioDocument(const Scenario& scenario);

/// One line on the conditions of a scenario's ensemble: noise, delay,
/// torque limit, control periods, box, horizon.
std::string DescribeConditions(const Scenario& scenario);

/// The registry's entries an ensemble draws, in the registry's order: its
/// box's keys, or its Gaussian's names.
std::vector<const PlantParameter*> DrawnParameterEntries(const EnsembleSpec& spec);
/// The plant parameters an ensemble draws, with their values in `plant`
/// (the parameter registry's keys and order: its box's keys, or its
/// Gaussian's names): {"m_c": 94.1, "F_v": [0.4, 0.5], ...}.
nlohmann::json DrawnParameters(const PlatformParams& plant, const EnsembleSpec& spec);
/// The same as text: "m_c 94.1 kg, F_v [0.4, 0.5] N m s/rad, ...".
std::string DrawnParametersText(const PlatformParams& plant, const EnsembleSpec& spec);

const ConfigSchema<Scenario>& ScenarioSchema();
std::vector<std::string> BuiltinScenarioNames();
/// The embedded YAML text of a built-in scenario, or empty when unknown.
std::string BuiltinScenarioText(const std::string& name);

/// Reads `t,x,y` waypoints; throws InputError naming the file and line.
void LoadWaypoints(const std::string& path, TrajectoryConfig& config);

}  // namespace asmc::app
