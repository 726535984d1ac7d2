#pragma once
/// The stress job: the adversarial worst case of a gain set. NLopt searches
/// the uncertainty box, the control period and the noise seed for the
/// member that maximises the member cost (or the failure margin), and the
/// result is set beside the worst of members sampled from the same box
/// (tuning/stress.h). Keys of the config: docs/tuning.md.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/fields.h"
#include "app/hooks.h"
#include "app/scenario_io.h"
#include "tuning/stress.h"

namespace asmc::app {

struct StressOptions {
  ScenarioRequest request;
  KeyFlags keys;  ///< the options that stand for keys of the stress config
  std::string gains;  ///< required: the gain set stressed
  std::string config;
  std::string objective;
  std::optional<double> tail_tolerance, torque_limit;
  std::vector<std::string> limits;
  std::string checkpoint;
  bool resume = false;
  std::vector<OptionRow> Rows();
  KeyTable Keys();
  Problem Validate() const;
};

struct StressSummary {
  LoadedScenario loaded;
  std::string gains;
  tuning::StressOptions options;
  tuning::ObjectiveSpec objective;
  tuning::StressResult result;
  std::string conditions;
  double time_offset = 0.0;
  bool stopped = false;

  nlohmann::json Document() const;  ///< the --out report
  std::string Markdown() const;
  std::string Text() const;  ///< what stress prints
  /// The worst member's run, one row a control step, for its figures.
  std::vector<LogRow> WorstRun() const;
};

StressSummary StressJob(const StressOptions& options, const Hooks& hooks = {});

}  // namespace asmc::app
