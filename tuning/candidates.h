#pragma once
/// Tuning several laws on the same members, and the recommendation among
/// them (`asmc tune --controller auto`, docs/tuning.md "Choosing the law").
/// A law that contains another as a special case (every ASMC variant
/// contains fixed-gain SMC at gamma = 0; adaptive super-twisting contains
/// super-twisting at alpha_rate = 0) starts its search from that law's
/// optimum as well, so that it ends no worse on the same members.

#include <string>
#include <vector>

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

struct CandidateResult {
  std::vector<Candidate> candidates;
  int chosen = -1;     ///< the recommended one: the lowest penalised cost
  std::string reason;  ///< one line on why
  bool complete = true;
};

/// Tunes each law of `laws` in turn on the same members (job j of the hooks
/// is laws[j]); a law whose contained law was tuned before starts from its
/// optimum as well. Bounds of `options` that a law has no parameter for are
/// left out of its space.
CandidateResult TuneCandidates(const Scenario& scenario, const TuneOptions& options,
                               const std::vector<std::string>& laws, const JobHooks& hooks);

}  // namespace asmc::tuning
