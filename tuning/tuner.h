#pragma once
/// Robust tuning: searches the gain space for the controller that minimises
/// the aggregated objective over a fixed ensemble of uncertain plants
/// (common random numbers: every candidate is scored on the same members,
/// with the same noise seeds and control periods).

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "core/ensemble.h"
#include "core/scenario.h"
#include "tuning/objective.h"
#include "tuning/parameter_space.h"
#include "tuning/search.h"
#include "tuning/validation.h"

namespace asmc::tuning {

struct TuneOptions {
  TuningSpace space;
  ObjectiveSpec objective;
  SearchOptions search;
  /// The tuning members: this many drawn from the scenario's ensemble (its
  /// box or Gaussian and its control periods) with the search's seed, and
  /// the box corners when asked. The scenario holds the one ensemble spec.
  int members = 16;
  bool corners = false;
  LongHorizon long_horizon;  ///< checked on the tuned set after the search
  int threads = 0;           ///< 0 = all cores
  Problem Validate() const;
};

struct TuneSummary {
  ControllerConfig best;  ///< the tuned controller
  Score best_score;       ///< its score on the tuning ensemble
  Score start_score;      ///< the score of the starting point
  SearchResult search;
  std::vector<std::string> variable_names;
  std::vector<VariableReport> variables;  ///< the tuned set in physical units
  std::vector<RunMetrics> best_runs;      ///< the tuned set on each tuning member
  std::vector<RunMetrics> long_runs;      ///< ... at the long horizon (empty when not checked)
  double long_duration = 0.0;
  int long_failures = 0;
  /// What a control engineer should know about the tuned set: variables at
  /// a bound, adaptation that is off, a peak torque set by the initial
  /// error, windup, the boundary-layer slope, failing members.
  std::vector<std::string> findings;
  /// False when a stop request ended the search: the tuned set's score and
  /// runs are those of its own evaluation where this process made it, and
  /// the start point and the long horizon are not evaluated again.
  bool complete = true;
  long long simulated_steps = 0;  ///< control steps simulated by fresh evaluations
  double fresh_time_s = 0.0;      ///< wall time of fresh evaluations
  int members = 0;

  double EvaluationsPerSecond() const;
  double StepsPerSecond() const;
  /// The summary lines: best cost, evaluations, rate, the variables in
  /// physical units with their ranges, then the findings.
  std::string Report() const;
};

class Tuner {
 public:
  /// Throws std::invalid_argument when the scenario or options are invalid.
  /// `extra` members (found by an adversary) are scored beside the drawn ones.
  Tuner(const Scenario& scenario, const TuneOptions& options, std::vector<EnsembleMember> extra = {});

  const ParameterMap& map() const { return map_; }
  const std::vector<EnsembleMember>& members() const { return members_; }
  /// The search's start: the scenario's own gains (clamped to the bounds),
  /// unless SetStartPoint gave another.
  std::vector<double> StartPoint() const;
  void SetStartPoint(const std::vector<double>& x) { start_ = x; }
  /// Controllers evaluated before the search (Search::seeds), encoded in
  /// this law's space: the optimum of a law it contains, for one.
  void AddSeed(const ControllerConfig& c) { seeds_.push_back(map_.Encode(c)); }
  /// Scores a decision vector on the tuning ensemble.
  Score ScoreOf(const std::vector<double>& x) const;
  /// The runs of a controller on the tuning members (at `duration` when > 0).
  std::vector<RunMetrics> RunsOf(const ControllerConfig& controller, double duration = 0.0) const;
  const Scenario& scenario() const { return scenario_; }
  const TuneOptions& options() const { return options_; }
  /// The ensemble the tuning members are drawn from.
  static EnsembleSpec TuningEnsemble(const Scenario& scenario, const TuneOptions& options);

  std::function<void(const EvalRecord&, const SearchResult&)> on_evaluation;
  /// Ends the search (and the evaluation in flight) once set.
  const std::atomic<bool>* stop_flag = nullptr;
  /// Where the evaluations run (core/run_context.h); its stop request, or
  /// else stop_flag, ends them.
  RunContext context;

  TuneSummary Run(const std::vector<EvalRecord>& replay = {}, double time_offset = 0.0);
  /// For a tuned set that fails members of an identified (Gaussian)
  /// ensemble: the members again with each drawn parameter held at its
  /// estimate, and the one whose holding removes the most failures, named
  /// in a finding. Empty when nothing fails or the ensemble is not Gaussian.
  std::string RangeThatFails(const TuneSummary& summary) const;

 private:
  Scenario scenario_;
  TuneOptions options_;
  ParameterMap map_;
  std::vector<EnsembleMember> members_;
  std::vector<double> start_;
  std::vector<std::vector<double>> seeds_;
  mutable std::atomic<long long> steps_{0};
  RunContext Evaluations() const;
};

/// The findings of TuneSummary for a tuned set (exposed for tests).
std::vector<std::string> TuningFindings(const TuneSummary& summary, const Scenario& scenario,
                                        const ObjectiveSpec& objective);

}  // namespace asmc::tuning
