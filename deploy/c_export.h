#pragma once
/// The controller of a gain set as dependency-free C99 (docs/deploy.md):
/// the text of asmc_controller.h, of a C program that replays a simulator
/// run through it, and of that run. `asmc export` writes them; `asmc hil`
/// builds its controller from the header.

#include <string>
#include <utility>
#include <vector>

#include "core/scenario.h"

namespace asmc::deploy {

/// Where the exported controller came from, as its header's comment says.
struct ExportSource {
  std::string gains_path;  ///< the gain file as the user named it
  std::string gains_text;  ///< its bytes: the header records their fingerprint
  std::string scenario;    ///< where the scenario came from (a built-in, a file)
  /// The conditions it was tuned under: key, value as JSON text.
  std::vector<std::pair<std::string, std::string>> conditions;
  std::vector<std::string> findings;  ///< the findings of its tuning
};

/// asmc_controller.h: the scenario's controller (its law with the law's
/// state, gains, the nominal model, the surface, the friction compensation
/// and the torque limit) as C99 with <math.h> only.
std::string ControllerHeader(const Scenario& sc, const ExportSource& source);

/// asmc_replay.c: a C99 program that replays asmc_replay.csv through the
/// header and prints the largest torque difference; exit 1 above the
/// tolerance, 2 on a bad file.
extern const char* const kReplayProgram;

/// asmc_replay.csv: `duration` seconds of the scenario in the simulator,
/// one row per control step with what the controller read, its reference
/// and its command (after its limit, before the drive's delay). Throws
/// std::invalid_argument when the closed loop diverges or the run's
/// options do not validate.
std::string ReplayCsv(const Scenario& sc, double duration);

/// asmc_replay_counts.csv: the same run with the wheels' encoder counts in
/// place of the speeds (columns count1, count2), which asmc_replay.c feeds
/// to asmc_controller_step_counts; its speed noise, if any, is left out.
/// Empty when the scenario has no encoders.
std::string ReplayCountsCsv(const Scenario& sc, double duration);

}  // namespace asmc::deploy
