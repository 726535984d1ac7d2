#pragma once
/// The excite job: an open-loop wheel-torque input that makes a plant's
/// parameters identifiable (docs/identification.md, "Input design";
/// identification/input_design.h), for a scenario's plant, an identified
/// robot (--plant) or the robot an identification config describes.

#include <string>
#include <vector>

#include "app/fields.h"
#include "app/hooks.h"
#include "app/scenario_io.h"
#include "identification/input_design.h"

namespace asmc::app {

struct ExciteOptions {
  ScenarioRequest request;  ///< the plant (a scenario, or --plant params.json) and record.* sensor keys
  std::string config;       ///< an identification config: the robot it describes is the plant
  double duration = 60.0, rate = 100.0;
  double torque_limit = 0.0;  ///< [N m]; 0: the config's or the plant file's, else the scenario's
  double speed_limit = 0.0;   ///< [rad/s]; 0: the config's or the plant file's, else none
  std::vector<OptionRow> Rows();
  Problem Validate() const;
};

struct ExciteSummary {
  ident::InputDesign design;
  Scenario scenario;  ///< the plant's scenario with the input as its record.* keys (sensor keys kept)
  std::string robot;  ///< what the input is for: "the robot of FILE", or the scenario's name
  double torque_limit = 0.0, speed_limit = 0.0, duration = 0.0, rate = 0.0;
  std::string Csv() const;             ///< t,tau1,tau2
  nlohmann::json ScenarioDocument() const;
  std::string Text() const;  ///< the input, its information beside the default's, the relative standard errors
};

ExciteSummary ExciteJob(const ExciteOptions& options, const Hooks& hooks = {});

}  // namespace asmc::app
