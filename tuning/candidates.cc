#include "tuning/candidates.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/laws.h"
#include "core/stop.h"
#include "core/ensemble.h"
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
  result.lowest_tuning = result.chosen;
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

Problem RecommendRule::Validate() const {
  if (members < 10 || members > 1000000)
    return {"recommendation.members", "must be a whole number in [10, 1000000] (got " + std::to_string(members) + ")"};
  if (!(level > 0.0 && level <= 0.5))
    return {"recommendation.level", "must be a number in (0, 0.5] (got " + FormatNumber(level, 6) + ")"};
  if (!(margin >= 0.0 && margin <= 0.5))
    return {"recommendation.margin", "must be a number in [0, 0.5] (got " + FormatNumber(margin, 6) + ")"};
  if (resamples < 100 || resamples > 1000000)
    return {"recommendation.resamples",
            "must be a whole number in [100, 1000000] (got " + std::to_string(resamples) + ")"};
  return {};
}

std::string RecommendRule::Text() const {
  return "every tuned set scored on " + std::to_string(members) + " held-out members (seed " + std::to_string(seed) +
         "); a law is passed over for another only where that law's objective is lower by " +
         FormatNumber(100.0 * margin, 4) + " % or more and a one-sided Wilcoxon signed-rank test of the paired member "
         "costs, Holm-adjusted over every pair of laws, gives p < " + FormatNumber(level, 4) +
         "; the first law (the simplest: fixed-gain laws before the laws that contain them) that no other beats is "
         "recommended";
}

namespace {

/// "0.3 % [-0.1 %, 0.7 %]".
std::string PercentWithInterval(double d, const Interval& i) {
  return FormatNumber(100.0 * d, 3) + " % [" + FormatNumber(100.0 * i.low, 3) + " %, " + FormatNumber(100.0 * i.high, 3) +
         " %]";
}

std::string PValue(double p) { return p < 1e-4 ? "p < 1e-4" : "p = " + FormatNumber(p, 3); }

}  // namespace

void RecommendOnHeldOut(const Scenario& scenario, const TuneOptions& options, const RecommendRule& rule,
                        CandidateResult* result, const JobHooks& hooks) {
  if (Problem p = rule.Validate()) throw std::invalid_argument(p.Text());
  CandidateResult& r = *result;
  r.rule = rule;
  const std::vector<EnsembleMember> members = DrawHeldOut(scenario.plant, scenario.ensemble, rule.members, rule.seed);
  RunContext context = hooks.context;
  if (context.stop == nullptr) context.stop = hooks.stop_flag;
  const std::size_t n = r.candidates.size();
  std::vector<Score> scores(n);
  std::vector<std::vector<RunMetrics>> runs(n);
  if (hooks.on_progress)
    hooks.on_progress("scoring the " + std::to_string(n) + " tuned sets on " + std::to_string(rule.members) +
                      " held-out members (seed " + std::to_string(rule.seed) + ")");
  try {
    for (std::size_t j = 0; j < n; ++j) {
      if (r.candidates[j].tune.best_runs.empty()) continue;
      Scenario sc = scenario;
      sc.controller = r.candidates[j].tune.best;
      runs[j] = EvaluateEnsemble(sc, members, options.threads, nullptr, context);
      scores[j] = ScoreEnsemble(options.objective, runs[j]);
    }
  } catch (const asmc::Stopped&) {
    r.complete = false;
    r.reason += "; the job was stopped before the held-out comparison, so the law is the tuning members' choice";
    return;
  }
  // Every pair, the simpler first: the relative difference, its interval,
  // and the signed-rank test in the direction of the lower objective.
  std::vector<LawComparison> pairs;
  for (std::size_t a = 0; a < n; ++a) {
    if (runs[a].empty()) continue;
    for (std::size_t b = a + 1; b < n; ++b) {
      if (runs[b].empty()) continue;
      LawComparison c;
      c.simpler = static_cast<int>(a);
      c.other = static_cast<int>(b);
      c.contains = NestedLaw(r.candidates[b].law) == r.candidates[a].law;
      const double ja = scores[a].penalised, jb = scores[b].penalised;
      c.difference = (ja - jb) / ja;
      c.other_lower = jb < ja;
      std::vector<double> d(members.size());
      for (std::size_t i = 0; i < members.size(); ++i) {
        const double diff = scores[a].member_costs[i] - scores[b].member_costs[i];
        d[i] = c.other_lower ? diff : -diff;
      }
      c.test = WilcoxonSignedRank(d);
      std::vector<RunMetrics> ra(members.size()), rb(members.size());
      c.interval = PairedBootstrap(
          static_cast<int>(members.size()),
          [&](const std::vector<int>& idx) {
            for (std::size_t k = 0; k < idx.size(); ++k) {
              ra[k] = runs[a][static_cast<std::size_t>(idx[k])];
              rb[k] = runs[b][static_cast<std::size_t>(idx[k])];
            }
            const double sa = ScoreEnsemble(options.objective, ra).penalised;
            return (sa - ScoreEnsemble(options.objective, rb).penalised) / sa;
          },
          rule.resamples, 0.95, rule.seed + 7919 * a + b);
      pairs.push_back(c);
    }
  }
  std::vector<double> p(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) p[k] = pairs[k].test.p_value;
  const std::vector<double> adjusted = HolmAdjust(p);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    LawComparison& c = pairs[k];
    c.p_holm = adjusted[k];
    const double lower = c.other_lower ? scores[static_cast<std::size_t>(c.other)].penalised
                                       : scores[static_cast<std::size_t>(c.simpler)].penalised;
    const double higher = c.other_lower ? scores[static_cast<std::size_t>(c.simpler)].penalised
                                        : scores[static_cast<std::size_t>(c.other)].penalised;
    c.decisive = lower <= (1.0 - rule.margin) * higher && lower < higher && c.p_holm < rule.level;
  }
  // The first candidate that no other beats. The lowest held-out objective
  // is never beaten, so there is one.
  auto beaten = [&](int j) -> const LawComparison* {
    for (const LawComparison& c : pairs)
      if (c.decisive && ((c.simpler == j && c.other_lower) || (c.other == j && !c.other_lower))) return &c;
    return nullptr;
  };
  int chosen = -1, lowest = -1;
  for (std::size_t j = 0; j < n; ++j) {
    if (runs[j].empty()) continue;
    if (lowest < 0 || scores[j].penalised < scores[static_cast<std::size_t>(lowest)].penalised) lowest = static_cast<int>(j);
    if (chosen < 0 && beaten(static_cast<int>(j)) == nullptr) chosen = static_cast<int>(j);
  }
  if (chosen < 0) throw InternalError("RecommendOnHeldOut: every law is beaten, the lowest one included");
  const auto pair_of = [&](int x, int y) -> const LawComparison& {
    for (const LawComparison& c : pairs)
      if ((c.simpler == x && c.other == y) || (c.simpler == y && c.other == x)) return c;
    throw InternalError("RecommendOnHeldOut: no comparison of two scored laws");
  };
  const auto& law = [&](int j) -> const std::string& { return r.candidates[static_cast<std::size_t>(j)].law; };
  const auto value = [&](int j) { return FormatNumber(scores[static_cast<std::size_t>(j)].penalised, 4); };
  std::ostringstream why;
  why << law(chosen) << " on " << rule.members << " held-out members (objective " << value(chosen) << "): ";
  if (chosen == lowest) {
    why << "the lowest objective";
  } else {
    const LawComparison& c = pair_of(chosen, lowest);  // chosen < lowest: the lowest is never beaten
    const double d = c.difference;
    why << "no law beats it by the " << FormatNumber(100.0 * rule.margin, 3) << " % margin at level "
        << FormatNumber(rule.level, 3) << "; the lowest, " << law(lowest) << " (" << value(lowest) << "), is "
        << PercentWithInterval(d, c.interval) << " lower, " << PValue(c.p_holm) << " (Holm)";
  }
  // The laws that contain the chosen one, and why they were not taken.
  for (const LawComparison& c : pairs) {
    if (c.simpler != chosen || !c.contains || c.other == lowest) continue;
    why << "; " << law(c.other) << ", which contains it, " << (c.other_lower ? "is " : "is not lower: ")
        << PercentWithInterval(c.difference, c.interval) << (c.other_lower ? " lower, " : ", ") << PValue(c.p_holm);
  }
  if (chosen != r.lowest_tuning)
    why << "; on the " << r.candidates[static_cast<std::size_t>(r.lowest_tuning)].tune.members
        << " tuning members " << law(r.lowest_tuning) << " was lowest";
  if (!r.complete) why << "; the comparison was stopped before every law was tuned";
  r.chosen = chosen;
  r.reason = why.str();
  r.held_out = true;
  r.held_out_scores = std::move(scores);
  r.held_out_runs = std::move(runs);
  r.comparisons = std::move(pairs);
}

}  // namespace asmc::tuning
