#pragma once
/// The tuning configuration file (`asmc tune --config tune.yaml`): variable
/// bounds, objective, constraints, search and ensemble. Keys and defaults:
/// docs/tuning.md.

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "cli/config_schema.h"
#include "core/scenario.h"
#include "tuning/tuner.h"

namespace asmc::app {

struct TuneConfig {
  tuning::TuneOptions options;
  /// Variables fixed at the scenario's value ("variables.gamma1: scenario").
  std::set<std::string> fixed_from_scenario;
};

/// Defaults: docs/tuning.md (sat switching, two-stage search, 16 members).
TuneConfig DefaultTuneConfig();
const ConfigSchema<TuneConfig>& TuneConfigSchema();
/// Reads a tuning config file on top of the defaults; throws InputError.
void ApplyTuneConfigFile(const std::string& path, TuneConfig& config, Provenance& provenance);
/// Resolves "scenario" fixed values from the scenario's controller.
void ResolveFixedFromScenario(TuneConfig& config, const ControllerConfig& scenario_controller);

/// Canonical JSON of a scenario / a tuning job, for reports and fingerprints.
nlohmann::json ScenarioToJson(const Scenario& scenario);
nlohmann::json EnsembleToJson(const EnsembleSpec& spec);
nlohmann::json TuneOptionsToJson(const tuning::TuneOptions& options);
/// FNV-1a 64-bit hash of a JSON dump, as 16 hex digits.
std::string Fingerprint(const nlohmann::json& j);

}  // namespace asmc::app
