#pragma once
/// The tuning configuration file (`asmc tune --config tune.yaml`): variable
/// bounds, objective, constraints, search and ensemble. Keys and defaults:
/// docs/tuning.md.

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

#include "app/config_schema.h"
#include "app/fields.h"
#include "app/gains_io.h"
#include "core/scenario.h"
#include "tuning/candidates.h"
#include "tuning/stress.h"
#include "tuning/tuner.h"

namespace asmc::app {

struct TuneConfig {
  tuning::TuneOptions options;
  /// The config's scenario section: scenario keys applied on top of the
  /// scenario (null when the config has none).
  YAML::Node scenario;
  /// Variables fixed at the scenario's value ("variables.gamma1: scenario").
  std::set<std::string> fixed_from_scenario;
  /// A law that contains another (NestedLaw) is tuned after it, from its
  /// optimum as well ("nested"; --nested / --no-nested).
  bool nested = true;
  /// How --controller auto recommends a law (recommendation.*).
  tuning::RecommendRule recommend;
};

/// The search.* keys of a config whose target holds a tuning::SearchOptions
/// (tune and stress configs); `get` returns it. The keys the flags stand
/// for have getters, from which their help takes the defaults.
template <typename T, typename Get>
void AddSearchKeys(ConfigSchema<T>& s, Get get, const char* budget_help) {
  s.Document({"search.algorithm"},
             "NLopt name (`GN_CRS2_LM`, `GN_ISRES`, `GN_DIRECT_L`, `LN_BOBYQA`, `LN_SBPLX`, `LN_COBYLA`, "
             "...), `RANDOM`, or `default` (`GN_CRS2_LM`, then `LN_BOBYQA` from its best)");
  s.Document({"search.local_algorithm"}, "the polish of `default`, and the subsidiary of `AUGLAG`/`MLSL`");
  s.Document({"search.global_share"}, "budget share of the global stage of `default`");
  s.Document({"search.budget", "search.max_time", "search.seed"}, budget_help);
  s.Add(
      "search.algorithm",
      [get](T& t, const YAML::Node& n) {
        const std::string name = ToText(n);
        if (std::string why = tuning::CheckAlgorithm(name); !why.empty()) throw ValueError(why);
        get(t).algorithm = name;
      },
      [get](const T& t) { return nlohmann::json(get(t).algorithm); });
  AddText(s, "search.local_algorithm", [get](auto& t) -> auto& { return get(t).local_algorithm; });
  AddNumber(s, "search.global_share", [get](auto& t) -> auto& { return get(t).global_share; }, 0.0, 1.0);
  AddCount(s, "search.budget", 1, 100000000, [get](auto& t) -> auto& { return get(t).budget; });
  AddNumber(s, "search.max_time", [get](auto& t) -> auto& { return get(t).max_time; }, 0.0, 1e9);
  AddSeed(s, "search.seed", [get](auto& t) -> auto& { return get(t).seed; });
}

/// The option rows of tune and stress that are the same: the search keys of
/// their configs (algorithm, budget, max time, seed) and the threads.
std::vector<OptionRow> SearchRows();

/// Defaults: docs/tuning.md (sat switching, two-stage search, 16 members).
TuneConfig DefaultTuneConfig();
const ConfigSchema<TuneConfig>& TuneConfigSchema();
/// The stress config (`asmc stress --config`): target, search, sampled
/// members, threads.
const ConfigSchema<tuning::StressOptions>& StressConfigSchema();
/// Reads a tuning config file on top of the defaults; throws InputError.
void ApplyTuneConfigFile(const std::string& path, TuneConfig& config, Provenance& provenance);
/// Resolves "scenario" fixed values from the scenario's controller.
void ResolveFixedFromScenario(TuneConfig& config, const ControllerConfig& scenario_controller);


/// Canonical JSON of an ensemble / a tuning job, for reports and fingerprints.
nlohmann::json EnsembleToJson(const EnsembleSpec& spec);
nlohmann::json TuneOptionsToJson(const tuning::TuneOptions& options);
/// The objective a gain file was tuned with, unless `flag` (--objective) gives one.
tuning::ObjectiveSpec ResolveObjective(const GainsFile& gains, const std::string& flag);
/// The failure criteria of recorded conditions (the defaults without them),
/// then the flags: --tail-tolerance (< 0: not given), --torque-limit (< 0:
/// not given, 0: none) and --limit METRIC=MAX|none.
tuning::FailureCriteria ResolveCriteria(const nlohmann::json& recorded, const std::string& gains_path,
                                        std::optional<double> tail_tolerance, std::optional<double> torque_limit,
                                        const std::vector<std::string>& limits);

/// Failure criteria as {metric: limit}, and back (unlisted metrics: no limit).
nlohmann::json CriteriaToJson(const tuning::FailureCriteria& criteria);
tuning::FailureCriteria CriteriaFromJson(const nlohmann::json& j, const std::string& source);
/// FNV-1a 64-bit hash of a JSON dump, as 16 hex digits.
std::string Fingerprint(const nlohmann::json& j);

}  // namespace asmc::app
