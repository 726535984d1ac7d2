#pragma once
/// Where adaptation pays (docs/tuning.md): the laws of a comparison, each
/// as tuned or tuned again in every cell, scored on the same held-out
/// members over a grid of event size and noise level; each adaptive law
/// family's best member against the fixed-gain law it contains.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/ensemble.h"
#include "core/scenario.h"
#include "tuning/candidates.h"
#include "tuning/objective.h"
#include "tuning/robust.h"

namespace asmc::tuning {

/// An adaptive law family against the fixed-gain law it contains.
struct LawFamily {
  const char* name;
  const char* fixed;
  std::vector<std::string> adaptive;
};
/// Every law that contains another, with its names, against that law
/// (kContains, kFamily in core/law.h), in registry order.
const std::vector<LawFamily>& AdaptiveFamilies();

/// The scenario of one cell: the recorded events' sizes (load and terrain
/// changes) scaled by `events` and the sensor noise by `noise`.
Scenario MapCell(const Scenario& scenario, double events, double noise);

struct AdaptationMapOptions {
  std::vector<double> events, noise;  ///< the scales of the grid's rows and columns
  int members = 100;                  ///< held-out members per cell
  std::uint64_t seed = 1;
  int threads = 0;
  /// Every law tuned again in every cell with these options (else as given).
  std::optional<TuneOptions> retune;
};

struct MapLawScore {
  std::string law;
  double cost = 0.0, tail_rms_mm = 0.0;
  int failures = 0, diverged = 0;
};
struct MapFamilyRatio {
  std::string family, best_adaptive, fixed;
  double ratio = 0.0;  ///< below 1: adaptation pays; 0 when the family has no law in the comparison
  bool present = false;  ///< the comparison holds the fixed law and one of the family
};
struct MapCellResult {
  double events = 0.0, noise = 0.0;
  bool tuned_here = false;
  std::vector<MapLawScore> laws;
  std::vector<MapFamilyRatio> families;  ///< one per AdaptiveFamilies(), ratio 0 where absent
};

struct AdaptationMap {
  std::vector<MapCellResult> cells;  ///< events major, noise minor
  /// One sentence per family: where adaptation lowers and raises the objective by more than 2 %.
  std::string Reading(const AdaptationMapOptions& options) const;
  /// ratio[f][cell]
  std::vector<std::vector<double>> Ratios() const;
};

/// The map of `controllers` (one per law of `laws`). `cell_done` (may be
/// empty) gets each cell as it ends; `hooks` the retuning's evaluations
/// (job j is laws[j]) and the context every evaluation runs under.
AdaptationMap MapAdaptation(const Scenario& scenario, const std::vector<std::string>& laws,
                            const std::vector<ControllerConfig>& controllers, const ObjectiveSpec& objective,
                            const AdaptationMapOptions& options, const JobHooks& hooks,
                            const std::function<void(std::size_t at, const MapCellResult&)>& cell_done = {});

}  // namespace asmc::tuning
