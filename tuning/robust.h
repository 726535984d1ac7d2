#pragma once
/// Two tuning jobs built on the tuner: adversarial enlargement of the
/// tuning ensemble (tune, stress, add the worst member found, tune again),
/// and a trade-off front between two metrics by epsilon-constraints
/// (docs/tuning.md, "Adversarial tuning" and "Trade-off front").

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "tuning/stress.h"
#include "tuning/tuner.h"

namespace asmc::tuning {

struct AdversarialOptions {
  int rounds = 3;        ///< at most this many enlargements
  double margin = 0.10;  ///< stop when the adversary beats the tuning members' worst by no more than this share
  StressOptions stress;
  Problem Validate() const;
};

/// One round: the tuning job, then the adversary on its gains.
struct AdversarialRound {
  TuneSummary tune;
  StressResult stress;
  double members_worst = 0.0;  ///< worst member cost on the (enlarged) tuning ensemble
  double worst = 0.0;          ///< worst case found: max(adversary, members_worst)
  bool accepted = false;       ///< kept, because it did not make the worst case worse
};

struct AdversarialResult {
  std::vector<AdversarialRound> rounds;
  int chosen = 0;  ///< the round whose gains are returned
  std::string stop_reason;
  std::vector<EnsembleMember> added;  ///< the members the adversary added
};

/// Callbacks and replay shared by the jobs below. `replay[r]` holds the
/// recorded evaluations of tuning job r (round, or front point).
struct JobHooks {
  std::function<void(int job, const EvalRecord&, const SearchResult&)> on_evaluation;
  std::function<void(const std::string&)> on_progress;  ///< one line per round or point
  const std::atomic<bool>* stop_flag = nullptr;
  RunContext context;  ///< where the evaluations run (core/run_context.h)
  std::vector<std::vector<EvalRecord>> replay;
};

/// Tunes, then repeatedly adds the adversary's worst member and tunes again
/// from the last gains. A round is accepted only when its worst case
/// (adversary and members alike) is no worse than the last accepted one,
/// so the worst case never grows; the job stops when the adversary finds
/// nothing worse than the members' worst by more than the margin, when a
/// round is not accepted, or after the rounds.
AdversarialResult TuneAdversarially(const Scenario& scenario, const TuneOptions& options,
                                    const AdversarialOptions& adversarial, const JobHooks& hooks);

struct ParetoOptions {
  int a = 0, b = 0;  ///< metric indices: minimise a, with b bounded
  int points = 7;    ///< including both ends
  Problem Validate() const;
};

struct ParetoPoint {
  double level = 0.0;  ///< the bound on b (infinity at the a end)
  TuneSummary tune;
  double a = 0.0, b = 0.0;  ///< aggregates over the tuning members
  bool dominated = false;
  int search = -1;   ///< the search that made it, as the progress lines and the trace number it
  int repeats = -1;  ///< an earlier point with the same a and b (the bound did not bind), or -1
  /// The bounds this point was tuned under that its set breaks (its bound
  /// on b among them), one line each; empty when all hold.
  std::vector<std::string> broken;
};

struct ParetoResult {
  std::vector<ParetoPoint> points;  ///< by increasing b
  int knee = -1;                    ///< the non-dominated point farthest from the line between the ends
  /// The least-a set has b no higher than the least-b set: a and b do not
  /// trade off on these members, and no bounded point was searched.
  bool no_trade_off = false;
  /// A defect of asmc that ended the front early: the points before it
  /// are kept; empty when the front is complete.
  std::string defect;
};

/// Orders a front's points by increasing b, marks the dominated ones and
/// those that repeat an earlier point, and picks the knee.
void FinishFront(ParetoResult& result, std::vector<ParetoPoint> points);

/// The trade-off front: the two ends (minimise a alone, then b alone),
/// then a minimised with the aggregate of b bounded at evenly spaced levels
/// between the ends, each started from the previous point's gains.
ParetoResult TradeOffFront(const Scenario& scenario, const TuneOptions& options, const ParetoOptions& pareto,
                           const JobHooks& hooks);

}  // namespace asmc::tuning
