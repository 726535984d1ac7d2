#include "tuning/candidates.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/laws.h"
#include "core/stop.h"
#include "core/format.h"

namespace asmc::tuning {

std::string NestedLaw(const std::string& type) {
  std::string inner;
  Laws::ForEach([&](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    for (const char* n : L::kNames)
      if (type == n && L::kContains != nullptr) inner = L::kContains;
  });
  return inner;
}

namespace {
/// Law L can become law I (it declares Embed(const I&, gap)).
template <typename L, typename I>
concept EmbedsFrom = requires(L& l, const I& i, double gap) { l.Embed(i, gap); };

/// l.Embed(i, gap) where L declares it; false where it does not.
template <typename L, typename I>
bool EmbedOne(L& l, const I& i, double gap) {
  if constexpr (EmbedsFrom<L, I>) {
    l.Embed(i, gap);
    return true;
  } else {
    return false;
  }
}
}  // namespace

ControllerConfig EmbedNested(const ControllerConfig& inner, const std::string& outer, double gap) {
  if (NestedLaw(outer) != inner.type)
    throw InternalError("EmbedNested: '" + outer + "' does not contain '" + inner.type + "'");
  ControllerConfig c = inner;
  c.type = outer;
  bool embedded = false;
  // The outer law's Embed, given the inner law's parameters (core/law.h).
  Laws::ForEach([&](const auto* outer_tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(outer_tag)>>;
    if (std::find(L::kNames.begin(), L::kNames.end(), outer) == L::kNames.end()) return;
    Laws::ForEach([&](const auto* inner_tag) {
      using I = std::remove_cv_t<std::remove_pointer_t<decltype(inner_tag)>>;
      if (std::find(I::kNames.begin(), I::kNames.end(), inner.type) == I::kNames.end()) return;
      embedded = EmbedOne(c.template law<L>(), inner.template law<I>(), gap) || embedded;
    });
  });
  if (!embedded)
    throw InternalError("EmbedNested: '" + outer + "' declares it contains '" + inner.type +
                        "' but has no Embed for it (core/law.h)");
  return c;
}

TuneSummary EmbedNestedSummary(const TuneSummary& inner, const TuneOptions& outer) {
  TuneSummary s = inner;
  s.best = EmbedNested(inner.best, outer.space.type, outer.space.gain_gap);
  const ParameterMap map(outer.space);
  s.search.best_x = map.Encode(s.best);
  s.variable_names = map.names();
  s.variables = map.Report(s.best);
  s.complete = false;
  s.findings.push_back("the job was stopped while it tuned " + inner.best.type + ", which " + outer.space.type +
                       " contains: the set written is that law's best so far, as " + outer.space.type +
                       " with its adaptation off; resume from the checkpoint to tune " + outer.space.type +
                       " itself");
  return s;
}

std::vector<std::string> AutoCandidates() {
  // The laws that contain none first, then the others, each in registry
  // order: a law is tuned after the law it contains.
  std::vector<std::string> plain, nesting;
  Laws::ForEach([&](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    for (std::size_t v = 0; v < L::kNames.size(); ++v)
      if (L::kCompared[v]) (L::kContains == nullptr ? plain : nesting).emplace_back(L::kNames[v]);
  });
  plain.insert(plain.end(), nesting.begin(), nesting.end());
  return plain;
}

std::string ContainmentText() {
  std::string text;
  Laws::ForEach([&](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    if (L::kContains == nullptr) return;
    std::string names;
    for (std::size_t v = 0; v < L::kNames.size(); ++v)
      names += (v == 0 ? "" : (v + 1 == L::kNames.size() ? " and " : ", ")) + std::string(L::kNames[v]);
    text += (text.empty() ? "" : "; ") + std::string(L::kContains) + " in " + names;
  });
  return text;
}

TuneOptions OptionsForLaw(const TuneOptions& options, const std::string& law) {
  TuneOptions o = options;
  o.space.type = law;
  const auto params = SpaceParameters(law, o.space.switching);
  for (auto it = o.space.bounds.begin(); it != o.space.bounds.end();) {
    const bool known =
        std::any_of(params.begin(), params.end(), [&](const auto& p) { return p.name == it->first; });
    it = known || it->first == "width" ? std::next(it) : o.space.bounds.erase(it);
  }
  for (auto it = o.space.shared.begin(); it != o.space.shared.end();) {
    const bool known =
        std::any_of(params.begin(), params.end(), [&](const auto& p) { return p.name == *it; });
    it = known ? std::next(it) : o.space.shared.erase(it);
  }
  return o;
}

CandidateResult TuneCandidates(const Scenario& scenario, const TuneOptions& options,
                               const std::vector<std::string>& laws, const JobHooks& hooks) {
  if (laws.empty()) throw std::invalid_argument("auto: no law to compare");
  CandidateResult result;
  for (std::size_t j = 0; j < laws.size(); ++j) {
    const std::string& law = laws[j];
    Scenario sc = scenario;
    sc.controller.type = law;
    Tuner tuner(sc, OptionsForLaw(options, law));
    Candidate cand;
    cand.law = law;
    const std::string inner = NestedLaw(law);
    for (const Candidate& done : result.candidates) {
      if (done.law != inner || done.tune.best_runs.empty()) continue;
      tuner.AddSeed(EmbedNested(done.tune.best, law, options.space.gain_gap));
      cand.seeded_from = inner;
      cand.seed_cost = done.tune.best_score.penalised;
    }
    tuner.stop_flag = hooks.stop_flag;
    tuner.context = hooks.context;
    const int job = static_cast<int>(j);
    if (hooks.on_evaluation)
      tuner.on_evaluation = [&hooks, job](const EvalRecord& r, const SearchResult& s) {
        hooks.on_evaluation(job, r, s);
      };
    const std::vector<EvalRecord> none;
    const auto& replay = j < hooks.replay.size() ? hooks.replay[j] : none;
    try {
      cand.tune = tuner.Run(replay);
    } catch (const asmc::Stopped&) {
      if (result.candidates.empty()) throw;
      result.complete = false;
      break;
    }
    if (hooks.on_progress)
      hooks.on_progress("law " + law + ": cost " + FormatNumber(cand.tune.best_score.cost, 4) +
                        (cand.seeded_from.empty() ? std::string()
                                                  : " (started also from the " + cand.seeded_from +
                                                        " optimum, " + FormatNumber(cand.seed_cost, 4) + ")"));
    const bool stopped = !cand.tune.complete;
    result.candidates.push_back(std::move(cand));
    if (stopped) {
      result.complete = false;
      break;
    }
  }
  // The recommendation: the lowest penalised cost, where ties go to the
  // law listed first (the simpler one).
  for (std::size_t j = 0; j < result.candidates.size(); ++j) {
    const auto& c = result.candidates[j];
    if (c.tune.best_runs.empty()) continue;
    if (result.chosen < 0 ||
        c.tune.best_score.penalised <
            result.candidates[static_cast<std::size_t>(result.chosen)].tune.best_score.penalised)
      result.chosen = static_cast<int>(j);
  }
  if (result.chosen < 0) throw asmc::Stopped();
  const Candidate& best = result.candidates[static_cast<std::size_t>(result.chosen)];
  std::ostringstream why;
  why << best.law << " has the lowest penalised cost on the " << best.tune.members << " tuning members ("
      << FormatNumber(best.tune.best_score.penalised, 4) << ")";
  double runner = std::numeric_limits<double>::infinity();
  std::string runner_law;
  for (const auto& c : result.candidates)
    if (c.law != best.law && !c.tune.best_runs.empty() && c.tune.best_score.penalised < runner)
      runner = c.tune.best_score.penalised, runner_law = c.law;
  if (!runner_law.empty()) why << "; next " << runner_law << " (" << FormatNumber(runner, 4) << ")";
  if (!result.complete) why << "; the comparison was stopped before every law was tuned";
  result.reason = why.str();
  return result;
}

}  // namespace asmc::tuning
