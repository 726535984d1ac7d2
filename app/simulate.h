#pragma once
/// The simulate job: one closed-loop run of a scenario (its log and
/// metrics), or a wheel log of its plant recorded with its record.* keys.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/fields.h"
#include "app/hooks.h"
#include "app/scenario_io.h"
#include "core/log_recorder.h"
#include "core/scenario.h"

namespace asmc::app {

/// The most a kept run log or a recorded log may hold in memory (4 GiB).
inline constexpr double kMaxLogBytes = 4.0 * 1073741824.0;

struct SimulateOptions {
  ScenarioRequest request;
  bool run = true;     ///< run the closed loop
  bool log = true;     ///< with run: keep its log (one row a control step)
  bool record = false;  ///< record a wheel log (record.* keys: excitation, rate, noise)
  /// --scenario, --set, --gains, ... (app/scenario_io.h).
  std::vector<OptionRow> Rows() { return ScenarioRows(request, true); }
  Problem Validate() const;
};

struct SimulateSummary {
  LoadedScenario loaded;
  bool ran = false;
  RunResult result;             ///< with ran
  std::vector<LogRow> log;      ///< with ran and log
  /// With ran and log, on the MuJoCo engine or with the pose from odometry:
  /// per step the true error, the slip ratios and the odometry's error.
  std::vector<ContactRow> contact;
  std::vector<LogSample> recorded;  ///< with record

  /// The metrics document (`simulate --metrics`): scenario, source,
  /// controller, switching, metrics.
  nlohmann::json Document() const;
  /// What simulate prints: the scenario, its controller and the metrics.
  std::string Text() const;
  /// One line on the recorded log, saying where it went.
  std::string RecordedText(const std::string& path) const;
};

/// Throws InputError for bad options or scenario files. A diverged run is
/// a result (result.metrics.diverged), not an error.
SimulateSummary SimulateJob(const SimulateOptions& options, const Hooks& hooks = {});

}  // namespace asmc::app
