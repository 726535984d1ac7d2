#pragma once
/// Tuning several laws on the same members, and the recommendation among
/// them (`asmc tune --controller auto`, docs/tuning.md "Choosing the law").
/// A law that contains another as a special case (every ASMC variant
/// contains fixed-gain SMC at gamma = 0; adaptive super-twisting contains
/// super-twisting at alpha_rate = 0) starts its search from that law's
/// optimum as well, so that it ends no worse on the same members.

#include <cstdint>
#include <string>
#include <vector>

#include "tuning/paired_test.h"
#include "tuning/robust.h"
#include "tuning/tuner.h"

namespace asmc::tuning {

/// The law `type` contains as a special case, or "" where none.
std::string NestedLaw(const std::string& type);

/// A controller of law `outer` whose loop is that of `inner` (a law
/// NestedLaw(outer) names), to rounding: the adaptation is switched off and
/// the gain bounds are drawn in around the fixed gain, `gap` on each side.
ControllerConfig EmbedNested(const ControllerConfig& inner, const std::string& outer, double gap);

/// A job of law `outer` stopped while it tuned the law it contains: that
/// law's tuning so far (`inner`), as a tuning of `outer` (its best set
/// embedded by EmbedNested, in `outer`'s decision variables), with a
/// finding that says so.
TuneSummary EmbedNestedSummary(const TuneSummary& inner, const TuneOptions& outer);

/// The laws `--controller auto` compares, each after the law it contains.
std::vector<std::string> AutoCandidates();
/// Which law contains which, from the registry (kContains): "smc in asmc,
/// asmc-projected, ... and asmc-equivalent; super-twisting in
/// adaptive-super-twisting", for help texts and messages.
std::string ContainmentText();

/// The options with the space set to `law`, keeping only the bounds and
/// shared names it has a parameter for.
TuneOptions OptionsForLaw(const TuneOptions& options, const std::string& law);

struct Candidate {
  std::string law;
  TuneSummary tune;
  std::string seeded_from;  ///< the contained law whose optimum was a start, or ""
  double seed_cost = 0.0;   ///< that optimum's penalised cost on these members
};

/// How `--controller auto` recommends a law (the tune config's
/// `recommendation.*` keys): every tuned set is scored on held-out members
/// of its own, and a law is passed over only where another is lower by the
/// practical margin and significantly so on those members.
struct RecommendRule {
  int members = 200;          ///< held-out members, drawn from the scenario's ensemble
  std::uint64_t seed = 5001;  ///< their seed (neither the tuning members' nor validate's default)
  double level = 0.05;        ///< family-wise level of the paired tests (Holm over every pair)
  double margin = 0.02;       ///< share of the higher objective by which the lower one must be lower
  int resamples = 2000;       ///< of the paired bootstrap interval (95 %)
  Problem Validate() const;
  /// "200 held-out members (seed 5001), one-sided Wilcoxon signed-rank ...".
  std::string Text() const;
};

/// Two tuned laws on the same held-out members, the simpler (listed first
/// in AutoCandidates) against the other.
struct LawComparison {
  int simpler = -1, other = -1;  ///< candidate indices
  bool contains = false;         ///< the other law contains the simpler one (NestedLaw)
  /// (J_simpler - J_other) / J_simpler of the held-out penalised
  /// objectives: > 0 where the other law is lower.
  double difference = 0.0;
  Interval interval;             ///< its 95 % paired bootstrap interval
  bool other_lower = false;      ///< the direction the test looked in: the lower objective's
  SignedRankTest test;           ///< of the member costs, in that direction
  double p_holm = 1.0;           ///< the test's p-value, Holm-adjusted over every pair
  bool decisive = false;         ///< the lower law beats the other: margin and p_holm < level
};

struct CandidateResult {
  std::vector<Candidate> candidates;
  int chosen = -1;     ///< the recommended one (by TuneCandidates: the lowest penalised tuning cost)
  std::string reason;  ///< one line on why
  bool complete = true;
  /// Set by RecommendOnHeldOut: each candidate on the held-out members (in
  /// candidate order; empty runs where a candidate was not tuned), every
  /// pair's comparison and the rule.
  bool held_out = false;
  RecommendRule rule;
  std::vector<Score> held_out_scores;
  std::vector<std::vector<RunMetrics>> held_out_runs;
  std::vector<LawComparison> comparisons;
  int lowest_tuning = -1;  ///< the candidate of lowest penalised cost on the tuning members
};

/// Tunes each law of `laws` in turn on the same members (job j of the hooks
/// is laws[j]); a law whose contained law was tuned before starts from its
/// optimum as well. Bounds of `options` that a law has no parameter for are
/// left out of its space. Each search starts from the scenario's
/// controller (its parameters of that law).
CandidateResult TuneCandidates(const Scenario& scenario, const TuneOptions& options,
                               const std::vector<std::string>& laws, const JobHooks& hooks);

/// The recommendation of `--controller auto`: scores every tuned candidate of
/// `result` on `rule.members` held-out members, compares each pair member
/// by member, and sets `chosen` to the first candidate (the simplest, in
/// AutoCandidates' order) that no other beats: lower by `rule.margin` of
/// its objective with a Holm-adjusted one-sided Wilcoxon p below
/// `rule.level`. A stop request leaves the tuning members' choice, with a
/// reason that says so.
void RecommendOnHeldOut(const Scenario& scenario, const TuneOptions& options, const RecommendRule& rule,
                        CandidateResult* result, const JobHooks& hooks);

}  // namespace asmc::tuning
