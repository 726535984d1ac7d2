#pragma once
/// Adversarial worst case of a fixed gain set: an NLopt search (global,
/// then local) over the uncertainty box, the control period and the noise
/// seed for the member that maximises the member cost or the failure
/// margin, on the nonlinear sampled-data loop itself; and, beside it, the
/// worst of a sample of members drawn from the same box, so the two can be
/// compared (docs/tuning.md, "Stress").

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/named.h"
#include "core/ensemble.h"
#include "core/plant_registry.h"
#include "core/scenario.h"
#include "tuning/objective.h"
#include "tuning/search.h"

namespace asmc::tuning {

/// What the adversary maximises for one member.
enum class StressTarget {
  kObjective,  ///< the member cost of the objective
  kMargin,     ///< the failure margin (value / limit, the largest; > 1 fails)
};
inline constexpr std::array<Named<StressTarget>, 2> kStressTargetNames = {
    {{"objective", StressTarget::kObjective}, {"margin", StressTarget::kMargin}}};
const char* ToString(StressTarget t);
bool ParseStressTarget(const std::string& text, StressTarget* out);

struct StressOptions {
  StressTarget target = StressTarget::kObjective;
  SearchOptions search;              ///< budget 200 by default
  int noise_seeds = 1024;            ///< the noise seed is searched among this many
  int sampled = 200;                 ///< members drawn for the comparison
  std::uint64_t sampled_seed = 2001;  ///< their seed (the noise seeds of the search come from it too)
  int threads = 0;
  StressOptions() { search.budget = 200; }
  Problem Validate() const;
};

/// One member and what it scored.
struct StressPoint {
  EnsembleMember member;
  RunMetrics metrics;
  double cost = 0.0;    ///< member cost of the objective
  double margin = 0.0;  ///< failure margin
  double value = 0.0;   ///< what the target reads
};

struct StressResult {
  StressPoint worst;          ///< the adversary's
  StressPoint sampled_worst;  ///< the worst of the sampled members
  int sampled = 0;
  int sampled_failures = 0;
  std::vector<std::string> variable_names;
  std::vector<double> lower, upper;
  SearchResult search;
  /// worst.value / sampled_worst.value: how much the search found beyond the sample.
  double Ratio() const;
};

class Adversary {
 public:
  /// `scenario.controller` is the gain set under stress. Throws
  /// std::invalid_argument when the scenario has no box to search (a
  /// Gaussian ensemble, or every range a single value).
  Adversary(const Scenario& scenario, const ObjectiveSpec& objective, const StressOptions& options);

  const std::vector<std::string>& names() const { return names_; }
  /// The member a decision vector describes, and back.
  EnsembleMember Decode(const std::vector<double>& x) const;
  std::vector<double> Encode(const EnsembleMember& member) const;
  /// Runs and scores one member.
  StressPoint Score(const EnsembleMember& member) const;
  /// Members from which the search starts, besides the worst sampled one.
  void SetStart(const EnsembleMember& member) { start_ = Encode(member); }

  std::function<void(const EvalRecord&, const SearchResult&)> on_evaluation;
  /// Ends the search (and the evaluation in flight) once set.
  const std::atomic<bool>* stop_flag = nullptr;
  /// Where the sampled members run (core/run_context.h); its stop request,
  /// or else stop_flag, ends them.
  RunContext context;

  /// Samples, then searches from the worst sample (or SetStart's member).
  StressResult Run(const std::vector<EvalRecord>& replay = {}, double time_offset = 0.0);

 private:
  /// One searched variable: a box parameter's wheel, the control period
  /// (param null, wheel 0) or the noise seed (param null, wheel 1).
  struct Variable {
    const PlantParameter* param;
    int wheel;
  };
  Scenario scenario_;
  ObjectiveSpec objective_;
  StressOptions options_;
  std::vector<Variable> vars_;
  std::vector<std::string> names_;
  std::vector<double> lower_, upper_;
  std::vector<double> start_;
};

}  // namespace asmc::tuning
