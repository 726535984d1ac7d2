#pragma once
/// The adaptation-map job: where adaptation pays. The laws of a `tune
/// --controller auto` comparison, as tuned (or tuned again in every cell),
/// scored on the same held-out members over a grid of event size and noise
/// level (tuning/adaptation_map.h; docs/tuning.md, "Where adaptation pays").

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/fields.h"
#include "app/hooks.h"
#include "app/scenario_io.h"
#include "tuning/adaptation_map.h"

namespace asmc::app {

struct AdaptationMapOptions {
  ScenarioRequest request;
  std::string gains;                     ///< a gain file with a comparison of laws
  std::string events = "0,0.5,1,1.5,2";  ///< scales of the recorded events' sizes
  std::string noise = "0,0.5,1,2,3";     ///< scales of the recorded noise
  long long ensemble = 100;              ///< held-out members per cell
  std::string seed;                      ///< required: not the tuning seed
  long long threads = 0;
  std::string retune;  ///< a tune config: tune every law again in each cell
  std::optional<long long> budget;  ///< evaluations of each of those tunings (default 300)
  std::vector<OptionRow> Rows();
  Problem Validate() const;
};

struct AdaptationMapSummary {
  LoadedScenario loaded;
  std::string gains, seed, retune_config;
  std::vector<std::string> laws;
  tuning::ObjectiveSpec objective;
  tuning::AdaptationMapOptions options;
  tuning::AdaptationMap map;
  nlohmann::json Document() const;  ///< the map (--out)
  std::string Markdown() const;     ///< its tables (--markdown)
  std::string Reading() const { return map.Reading(options); }
};

AdaptationMapSummary AdaptationMapJob(const AdaptationMapOptions& options, const Hooks& hooks = {});

}  // namespace asmc::app
