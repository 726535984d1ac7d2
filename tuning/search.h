#pragma once
/// Box-constrained derivative-free search with NLopt, in stages, with an
/// evaluation and wall-time budget, a seed that makes it repeatable, and
/// exact resume by replaying recorded evaluations into a rerun.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/problem.h"

namespace asmc::tuning {

/// What one evaluation of a decision vector returns.
struct Evaluation {
  double cost = 0.0;                ///< objective without constraint penalties
  double penalised = 0.0;           ///< cost plus penalties for violated constraints
  std::vector<double> constraints;  ///< g_i(x) <= 0 when satisfied
};
using EvaluateFn = std::function<Evaluation(const std::vector<double>& x)>;

struct SearchOptions {
  /// An NLopt algorithm name (GN_CRS2_LM, LN_BOBYQA, ...), "RANDOM" (uniform
  /// random search), or "default": GN_CRS2_LM then a local polish.
  std::string algorithm = "default";
  std::string local_algorithm = "LN_BOBYQA";  ///< polish of the default run, and subsidiary of AUGLAG/MLSL
  double global_share = 0.7;                  ///< share of the budget for the global stage of "default"
  int budget = 600;                           ///< evaluations in all
  double max_time = 0.0;                      ///< wall-time budget [s]; 0 = none
  std::uint64_t seed = 1;
  Problem Validate() const;
};

/// One evaluation as recorded (and replayed on resume).
struct EvalRecord {
  std::vector<double> x;
  Evaluation value;
  int stage = 0;
  double time_s = 0.0;  ///< elapsed job time when it finished
};

struct SearchResult {
  std::vector<double> best_x;
  Evaluation best;
  int best_index = -1;
  int evaluations = 0;  ///< including replayed ones
  int replayed = 0;
  int spot_checked = 0;  ///< replayed evaluations evaluated again, and matched
  double wall_time_s = 0.0;  ///< this run's time (replay included)
  std::string stop_reason;
  bool interrupted = false;
  std::vector<std::string> stage_algorithms;
  std::vector<EvalRecord> records;
};

/// Names accepted for SearchOptions::algorithm (derivative-free only).
std::vector<std::string> AlgorithmNames();
/// Empty when `name` is a usable algorithm, else why not (listing the valid ones).
std::string CheckAlgorithm(const std::string& name);
/// Whether the algorithm takes inequality constraints natively.
bool TakesConstraints(const std::string& name);

class Search {
 public:
  /// Throws std::invalid_argument on bad bounds or options.
  Search(std::vector<double> lower, std::vector<double> upper, std::vector<double> x0, int constraint_count,
         SearchOptions options);

  /// Called after every evaluation, replayed or fresh.
  std::function<void(const EvalRecord&, const SearchResult&)> on_evaluation;
  /// Points evaluated first, before the stages (clamped to the bounds): the
  /// optimum of a law this one contains, say, so that the search can only
  /// end at it or better.
  std::vector<std::vector<double>> seeds;
  /// When set and true, the run stops at the next evaluation (interrupted).
  /// An evaluation that throws Stopped (core/stop.h) is given up, not
  /// recorded, and stops the run the same way.
  const std::atomic<bool>* stop_flag = nullptr;

  /// Runs all stages. `replay` holds the evaluations of an earlier run with
  /// the same problem and options: they are returned instead of evaluated,
  /// which reproduces that run exactly, then the search goes on. Throws
  /// std::runtime_error if the replay does not match this run.
  SearchResult Run(const EvaluateFn& evaluate, const std::vector<EvalRecord>& replay = {},
                   double time_offset = 0.0);

 private:
  class RunState;
  std::vector<double> lower_, upper_, x0_;
  int constraint_count_;
  SearchOptions options_;
};

}  // namespace asmc::tuning
