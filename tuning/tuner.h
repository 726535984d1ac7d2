#pragma once
/// Robust tuning: searches the gain space for the controller that minimises
/// the aggregated objective over a fixed ensemble of uncertain plants
/// (common random numbers: every candidate is scored on the same members).

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "core/ensemble.h"
#include "core/scenario.h"
#include "tuning/objective.h"
#include "tuning/parameter_space.h"
#include "tuning/search.h"

namespace asmc::tuning {

struct TuneOptions {
  TuningSpace space;
  ObjectiveSpec objective;
  SearchOptions search;
  EnsembleSpec ensemble;  ///< the tuning members (seed: the job's seed)
  int threads = 0;        ///< 0 = all cores
  std::string Validate() const;
};

struct TuneSummary {
  ControllerConfig best;  ///< the tuned controller
  Score best_score;       ///< its score on the tuning ensemble
  Score start_score;      ///< the score of the starting point (the scenario's gains)
  SearchResult search;
  std::vector<std::string> variable_names;
  long long simulated_steps = 0;  ///< control steps simulated by fresh evaluations
  double fresh_time_s = 0.0;      ///< wall time of fresh evaluations
  int members = 0;

  double EvaluationsPerSecond() const;
  double StepsPerSecond() const;
  /// A few lines: best cost, evaluations, rate, the gains.
  std::string Report() const;
};

class Tuner {
 public:
  /// Throws std::invalid_argument when the scenario or options are invalid.
  Tuner(const Scenario& scenario, const TuneOptions& options);

  const ParameterMap& map() const { return map_; }
  const std::vector<EnsembleMember>& members() const { return members_; }
  /// The scenario's own gains as a decision vector (clamped to the bounds).
  std::vector<double> StartPoint() const;
  /// Scores a decision vector on the tuning ensemble.
  Score ScoreOf(const std::vector<double>& x) const;

  std::function<void(const EvalRecord&, const SearchResult&)> on_evaluation;
  const std::atomic<bool>* stop_flag = nullptr;

  TuneSummary Run(const std::vector<EvalRecord>& replay = {}, double time_offset = 0.0);

 private:
  Scenario scenario_;
  TuneOptions options_;
  ParameterMap map_;
  std::vector<EnsembleMember> members_;
  mutable std::atomic<long long> steps_{0};
};

}  // namespace asmc::tuning
