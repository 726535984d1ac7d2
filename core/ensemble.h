#pragma once
/// Uncertainty ensembles (docs/equations.md section 5): plants drawn from a seed.
/// Member k depends only on (seed, k), never on how many threads evaluate it.

#include <cstdint>
#include <map>
#include <utility>
#include <string>
#include <vector>

#include "core/platform.h"
#include "core/problem.h"
#include "core/simulator.h"

namespace asmc {

struct Range {
  double lo = 0.0, hi = 0.0;
};

struct PlantParameter;

/// Uniform box over uncertain plant parameters (any parameter of the
/// registry, core/plant_registry.h, by key; a per-wheel one drawn per
/// wheel). The default is the paper's box (docs/equations.md section 5).
struct UncertaintyBox {
  std::map<std::string, Range> ranges = {
      {"m_c", {94.0, 188.0}}, {"I_zzc", {6.609, 13.218}}, {"I_yy", {0.139, 0.278}}, {"F_v", {0.0, 1.0}}, {"F_s", {0.0, 2.0}}};
  /// The range of a key, or nullptr.
  const Range* Find(const std::string& key) const;
  /// The ranges in the registry's order: the order members draw them in.
  std::vector<std::pair<const PlantParameter*, Range>> Ordered() const;
  Problem Validate() const;
};

/// A multivariate normal over named parameters (SetNamedParameter names),
/// such as an identified estimate and its covariance. Draws that give a
/// non-physical plant are redrawn (up to 50 times, then the mean is used).
struct GaussianUncertainty {
  std::vector<std::string> names;
  std::vector<double> mean;
  std::vector<double> covariance;  ///< row-major, names.size() squared
  std::string source;              ///< where it came from, for reports
  bool Enabled() const { return !names.empty(); }
  Problem Validate() const;
};

struct EnsembleSpec {
  int size = 16;  ///< random members
  std::uint64_t seed = 1;
  bool corners = false;  ///< add the 2^n corners of the box's n ranges (32 for the paper's box)
  UncertaintyBox box;
  /// Control period drawn per member, uniform on [lo, hi] [s]; {0, 0} keeps
  /// the scenario's simulation.control_period for every member.
  Range control_period{0.0, 0.0};
  bool DrawsControlPeriod() const { return control_period.hi > 0.0; }
  GaussianUncertainty gaussian;  ///< when enabled, members are drawn from it instead of the box
  /// Events drawn per member, uniform on each range (docs/model.md,
  /// "Events"); a time range {0, 0} draws no such event.
  Range load_time{0.0, 0.0};      ///< [s]
  Range load_fraction{0.0, 0.0};  ///< [-]
  Range terrain_time{0.0, 0.0};   ///< [s]
  Range terrain_coulomb{0.0, 0.0};  ///< [N m]
  Range terrain_viscous{0.0, 0.0};  ///< [N m s]
  bool DrawsLoad() const { return load_time.hi > 0.0; }
  bool DrawsTerrain() const { return terrain_time.hi > 0.0; }
  Problem Validate() const;
};

struct EnsembleMember {
  PlatformParams plant;
  std::uint64_t noise_seed = 1;  ///< seed of this member's sensor noise
  double control_period = 0.0;   ///< this member's Ts [s]; 0 = the scenario's
  PlantEvents events;            ///< this member's events (none: the scenario's)
  std::string label;             ///< "random 3", "corner 17"
};

/// Random members first (in index order), then the corners when asked (box
/// only; a Gaussian ensemble has no corners). A drawn control period comes
/// from a stream of its own, so the plants and noise seeds of a seed are the
/// same with or without it; corners take the range's ends in turn.
/// Parameters outside the box keep their values from `base`.
std::vector<EnsembleMember> DrawEnsemble(const PlatformParams& base, const EnsembleSpec& spec);
/// `size` random members of the scenario's ensemble `spec` drawn with
/// `seed`, without its corners: a held-out sample (validation, stress's
/// sample, the recommendation, the adaptation map's cells).
std::vector<EnsembleMember> DrawHeldOut(const PlatformParams& base, EnsembleSpec spec, int size, std::uint64_t seed);

/// SplitMix64: a small, portable mixing function for derived seeds.
std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t stream);
/// Uniform double in [0, 1) from a 64-bit state, portable across platforms.
double UniformUnit(std::uint64_t& state);

}  // namespace asmc
