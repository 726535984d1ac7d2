// The tuner: the search finds known optima, the gain map keeps the
// orderings, objectives aggregate as defined, tuning beats the paper's gains
// and random search, results do not depend on the thread count, and a
// resumed job reaches the same point as an uninterrupted one.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/laws.h"
#include "core/scenario.h"
#include "core/stop.h"
#include "tuning/objective.h"
#include "tuning/paired_test.h"
#include "tuning/parameter_space.h"
#include "tuning/candidates.h"
#include "tuning/search.h"
#include "tuning/tuner.h"
#include "tuning/validation.h"

namespace asmc::tuning {
namespace {

Evaluation Unconstrained(double f) { return {f, f, {}}; }

TEST(SearchTest, DefaultTwoStageFindsTheMinimumOfAShiftedQuadratic) {
  const std::vector<double> c = {0.3, -1.2, 2.5, 0.05};
  auto f = [&](const std::vector<double>& x) {
    double s = 0;
    for (std::size_t i = 0; i < x.size(); ++i) s += (i + 1.0) * (x[i] - c[i]) * (x[i] - c[i]);
    return Unconstrained(s);
  };
  SearchOptions opt;
  opt.budget = 800;
  opt.seed = 3;
  Search search({-3, -3, -3, -3}, {3, 3, 3, 3}, {0, 0, 0, 0}, 0, opt);
  const SearchResult r = search.Run(f);
  ASSERT_EQ(r.stage_algorithms.size(), 2u);
  EXPECT_EQ(r.stage_algorithms[0], "GN_CRS2_LM");
  EXPECT_LE(r.evaluations, 800);
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_NEAR(r.best_x[i], c[i], 1e-4);
  EXPECT_LT(r.best.cost, 1e-7);
}

TEST(SearchTest, LocalAlgorithmsSolveRosenbrockAndRespectBounds) {
  auto rosen = [](const std::vector<double>& x) {
    return Unconstrained(100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2));
  };
  for (const char* algo : {"LN_BOBYQA", "LN_SBPLX", "LN_NELDERMEAD"}) {
    SearchOptions opt;
    opt.algorithm = algo;
    opt.budget = 3000;
    Search search({-2, -1}, {2, 3}, {-1.2, 1}, 0, opt);
    const SearchResult r = search.Run(rosen);
    EXPECT_NEAR(r.best_x[0], 1.0, 1e-3) << algo;
    EXPECT_NEAR(r.best_x[1], 1.0, 2e-3) << algo;
    for (const auto& rec : r.records) {
      EXPECT_GE(rec.x[0], -2.0);
      EXPECT_LE(rec.x[1], 3.0);
    }
  }
}

TEST(SearchTest, ConstrainedAlgorithmHonoursTheConstraint) {
  // min (x-2)^2 + (y-2)^2 subject to x + y <= 2: optimum (1, 1).
  auto f = [](const std::vector<double>& x) {
    const double cost = std::pow(x[0] - 2, 2) + std::pow(x[1] - 2, 2);
    const double g = x[0] + x[1] - 2.0;
    return Evaluation{cost, cost + 1e3 * std::max(0.0, g), {g}};
  };
  for (const char* algo : {"LN_COBYLA", "LN_SBPLX"}) {  // native constraint, then penalty
    SearchOptions opt;
    opt.algorithm = algo;
    opt.budget = 2000;
    EXPECT_EQ(TakesConstraints(algo), std::string(algo) == "LN_COBYLA");
    Search search({-5, -5}, {5, 5}, {0, 0}, 1, opt);
    const SearchResult r = search.Run(f);
    EXPECT_NEAR(r.best_x[0], 1.0, 2e-3) << algo;
    EXPECT_NEAR(r.best_x[1], 1.0, 2e-3) << algo;
    EXPECT_LE(r.best.constraints[0], 1e-6) << algo;
  }
}

TEST(SearchTest, SameSeedSameRunDifferentSeedDifferentRun) {
  auto f = [](const std::vector<double>& x) {
    return Unconstrained(std::sin(3 * x[0]) * std::cos(2 * x[1]) + 0.1 * x[0] * x[0]);
  };
  SearchOptions opt;
  opt.budget = 150;
  opt.algorithm = "GN_CRS2_LM";
  auto run = [&](std::uint64_t seed) {
    opt.seed = seed;
    return Search({-3, -3}, {3, 3}, {0, 0}, 0, opt).Run(f);
  };
  const SearchResult a = run(9), b = run(9), c = run(10);
  ASSERT_EQ(a.records.size(), b.records.size());
  for (std::size_t k = 0; k < a.records.size(); ++k) EXPECT_EQ(a.records[k].x, b.records[k].x);
  EXPECT_NE(a.records[5].x, c.records[5].x);
}

/// A kink-and-bowl objective on [-1, 1]^2 with its minimum at (0.7, -0.2).
Evaluation Kinked(const std::vector<double>& x) {
  return Unconstrained(std::pow(x[0] - 0.7, 2) + std::abs(x[1] + 0.2));
}

// An evaluation a stop request gives up (it throws Stopped) is not
// recorded: the search ends interrupted with the evaluations before it,
// and a resume from them reaches the uninterrupted result. A stop before
// the first evaluation ends has nothing to report: Stopped again.
TEST(SearchTest, AnEvaluationGivenUpByAStopIsNotRecorded) {
  const auto f = Kinked;
  SearchOptions opt;
  opt.budget = 80;
  const SearchResult full = Search({-1, -1}, {1, 1}, {0, 0}, 0, opt).Run(f);
  int calls = 0;
  const SearchResult part = Search({-1, -1}, {1, 1}, {0, 0}, 0, opt).Run([&](const std::vector<double>& x) {
    if (++calls == 31) throw Stopped();
    return f(x);
  });
  EXPECT_TRUE(part.interrupted);
  EXPECT_EQ(part.stop_reason, "interrupted");
  ASSERT_EQ(part.evaluations, 30);
  for (int k = 0; k < 30; ++k) EXPECT_EQ(part.records[k].x, full.records[k].x) << k;
  const SearchResult resumed = Search({-1, -1}, {1, 1}, {0, 0}, 0, opt).Run(f, part.records);
  EXPECT_EQ(resumed.best_x, full.best_x);
  EXPECT_EQ(resumed.evaluations, full.evaluations);
  EXPECT_THROW(Search({-1, -1}, {1, 1}, {0, 0}, 0, opt).Run([](const std::vector<double>&) -> Evaluation {
    throw Stopped();
  }),
               Stopped);
}

TEST(SearchTest, ReplayReproducesAndMismatchIsDetected) {
  const auto f = Kinked;
  SearchOptions opt;
  opt.budget = 120;
  const SearchResult full = Search({-1, -1}, {1, 1}, {0, 0}, 0, opt).Run(f);
  // Stop after 40 evaluations, then resume from those records.
  std::atomic<bool> stop{false};
  Search first({-1, -1}, {1, 1}, {0, 0}, 0, opt);
  first.stop_flag = &stop;
  first.on_evaluation = [&](const EvalRecord&, const SearchResult& so_far) {
    if (so_far.evaluations == 40) stop = true;
  };
  const SearchResult part = first.Run(f);
  EXPECT_TRUE(part.interrupted);
  EXPECT_EQ(part.evaluations, 40);
  int fresh = 0;
  const SearchResult resumed = Search({-1, -1}, {1, 1}, {0, 0}, 0, opt)
                                   .Run(
                                       [&](const std::vector<double>& x) {
                                         ++fresh;
                                         return f(x);
                                       },
                                       part.records);
  EXPECT_EQ(resumed.replayed, 40);
  // The first, best and last replays and up to three drawn ones are
  // evaluated again (and match); the rest are fresh.
  EXPECT_GE(resumed.spot_checked, 3);
  EXPECT_LE(resumed.spot_checked, 6);
  EXPECT_EQ(fresh, full.evaluations - 40 + resumed.spot_checked);
  EXPECT_EQ(resumed.best_x, full.best_x);
  EXPECT_EQ(resumed.best.cost, full.best.cost);
  // A replay from another problem is refused.
  std::vector<EvalRecord> wrong = part.records;
  wrong[3].x[0] += 1e-9;
  EXPECT_THROW(Search({-1, -1}, {1, 1}, {0, 0}, 0, opt).Run(f, wrong), std::runtime_error);
  // A recorded value that is not what its point evaluates to is refused,
  // whichever of the spot-checked replays it is: the best is always one.
  std::vector<EvalRecord> edited = part.records;
  const int last = static_cast<int>(edited.size()) - 1;
  edited[last].value.cost = edited[last].value.penalised = -1.0;  // now the best of the record
  try {
    Search({-1, -1}, {1, 1}, {0, 0}, 0, opt).Run(f, edited);
    ADD_FAILURE() << "an edited replay was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("evaluation 40 is recorded with cost -1"), std::string::npos) << e.what();
  }
}

TEST(SearchTest, BadOptions) {
  SearchOptions opt;
  opt.algorithm = "GN_NOPE";
  EXPECT_NE(opt.Validate().Text().find("valid: default, RANDOM, GN_DIRECT"), std::string::npos) << opt.Validate();
  opt.algorithm = "LD_LBFGS";
  EXPECT_NE(opt.Validate().Text().find("needs gradients"), std::string::npos);
  opt = SearchOptions{};
  opt.budget = 0;
  EXPECT_EQ(opt.Validate().Text().rfind("budget:", 0), 0u);
  EXPECT_THROW(Search({}, {}, {}, 0, SearchOptions{}), std::invalid_argument);
  EXPECT_THROW(Search({1}, {0}, {0}, 0, SearchOptions{}), std::invalid_argument);
  for (const char* a :
       {"GN_ISRES", "GN_DIRECT_L", "LN_COBYLA", "LN_SBPLX", "GN_CRS2_LM", "LN_BOBYQA", "GN_ESCH", "AUGLAG"})
    EXPECT_TRUE(CheckAlgorithm(a).empty()) << a;
}

TEST(ParameterMapTest, DecodedGainsAlwaysKeepTheirOrdering) {
  TuningSpace space;
  const ParameterMap map(space);
  std::uint64_t state = 5;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<double> x(map.size());
    for (std::size_t i = 0; i < x.size(); ++i)
      x[i] = map.lower()[i] + (map.upper()[i] - map.lower()[i]) * UniformUnit(state);
    const ControllerConfig c = map.Decode(x, ControllerConfig{});
    const AsmcLaw& a = c.law<AsmcLaw>();
    for (int ch = 0; ch < 2; ++ch) {
      ASSERT_LE(a.k_min[ch] + space.gain_gap, a.k_max[ch] + 1e-12);
      ASSERT_LE(a.k_min[ch], a.k_init[ch]);
      ASSERT_LE(a.k_init[ch], a.k_max[ch]);
      ASSERT_GE(c.lambda[ch], 0.2 - 1e-12);
      ASSERT_LE(c.lambda[ch], 5.0 + 1e-12);
      ASSERT_LE(a.k_max[ch], 80.0 + 1e-12);  // the declared range of k_max
    }
    ASSERT_TRUE(c.Validate().empty()) << c.Validate();
  }
}

TEST(ParameterMapTest, TheDecisionVectorFollowsTheDeclarations) {
  // Lambda first, the law's parameters in their declared order, the width last.
  const ParameterMap asmc(TuningSpace{});
  const std::vector<std::string> expected = {
      "lambda1", "lambda2",         "gamma1",          "gamma2",           "epsilon1",         "epsilon2", "k_min1",
      "k_min2",  "k_max1_fraction", "k_max2_fraction", "k_init1_fraction", "k_init2_fraction", "width"};
  EXPECT_EQ(asmc.names(), expected);
  TuningSpace smc;
  smc.type = "smc";
  EXPECT_EQ(ParameterMap(smc).names(), (std::vector<std::string>{"lambda1", "lambda2", "k1", "k2", "width"}));
  smc.switching = Switching::kSign;
  EXPECT_EQ(ParameterMap(smc).size(), 4u);  // no width for the sign law
}

TEST(ParameterMapTest, EncodeDecodeRoundTripAndFixedVariables) {
  TuningSpace space;
  space.Set("gamma", 1, Bound::Fixed(4.0));
  space.Set("k_init", 0, Bound::Fixed(40.0));
  space.Set("k_min", 0, Bound::Range(5, 30));
  space.Set("k_max", 0, Bound::Range(45, 60));
  space.shared.insert("epsilon");
  const ParameterMap map(space);
  EXPECT_EQ(std::count(map.names().begin(), map.names().end(), "gamma2"), 0);
  EXPECT_EQ(std::count(map.names().begin(), map.names().end(), "epsilon"), 1);
  ControllerConfig c;
  c.switching = Switching::kSat;
  c.lambda = {1.5, 2.5};
  AsmcLaw& a = c.law<AsmcLaw>();
  a.gamma = {7, 4};
  a.epsilon = {0.03, 0.03};
  a.k_min = {12, 18};
  a.k_max = {50, 30};
  a.k_init = {40, 22};
  c.width = 0.04;
  const ControllerConfig d = map.Decode(map.Encode(c), ControllerConfig{});
  const AsmcLaw& b = d.law<AsmcLaw>();
  for (int ch = 0; ch < 2; ++ch) {
    EXPECT_NEAR(d.lambda[ch], c.lambda[ch], 1e-12);
    EXPECT_NEAR(b.gamma[ch], a.gamma[ch], 1e-12);
    EXPECT_NEAR(b.epsilon[ch], a.epsilon[ch], 1e-12);
    EXPECT_NEAR(b.k_min[ch], a.k_min[ch], 1e-12);
    EXPECT_NEAR(b.k_max[ch], a.k_max[ch], 1e-12);
    EXPECT_NEAR(b.k_init[ch], a.k_init[ch], 1e-12);
  }
  EXPECT_NEAR(d.width, 0.04, 1e-12);
  EXPECT_EQ(b.k_init[0], 40.0);
}

TEST(ParameterMapTest, InconsistentSpacesAreRejected) {
  TuningSpace s;
  s.Set("lambda", 0, Bound::Range(3, 1));
  EXPECT_EQ(s.Validate(), "variables.lambda1: lower bound 3 is above upper bound 1");
  s = TuningSpace{};
  s.Set("k_min", 1, Bound::Range(1, 90));  // above the k_max range of 80
  EXPECT_EQ(s.Validate().Text().rfind("variables.k_max2:", 0), 0u) << s.Validate();
  s = TuningSpace{};
  s.Set("k_init", 0, Bound::Fixed(5.0));  // below the k_min upper bound 40
  EXPECT_EQ(s.Validate().Text().rfind("variables.k_init1:", 0), 0u) << s.Validate();
  s = TuningSpace{};
  s.Set("epsilon", 0, Bound::Range(0, 0.1));  // epsilon must be > 0
  EXPECT_EQ(s.Validate().Text().rfind("variables.epsilon1:", 0), 0u);
  s = TuningSpace{};
  s.Set("alpha", -1, Bound::Range(1, 2));
  EXPECT_EQ(s.Validate(), "variables.alpha: law 'asmc' has no such parameter");
  TuningSpace all;
  for (const char* name : {"lambda", "gamma", "epsilon", "k_min"}) all.Set(name, -1, Bound::Fixed(1.0));
  all.Set("k_max", -1, Bound::Fixed(2.0));
  all.Set("k_init", -1, Bound::Fixed(1.5));
  all.switching = Switching::kSign;
  const ParameterMap map(all);
  EXPECT_EQ(map.size(), 0u);
  EXPECT_THROW(Search(map.lower(), map.upper(), {}, 0, SearchOptions{}), std::invalid_argument);
}

TEST(ObjectiveTest, AggregatesAsDefined) {
  ObjectiveSpec s;
  const std::vector<double> c = {5, 1, 3, 2, 4, 10, 6, 7, 8, 9};
  s.aggregate = Aggregate::kMean;
  EXPECT_DOUBLE_EQ(AggregateCosts(s, c), 5.5);
  s.aggregate = Aggregate::kWorst;
  EXPECT_DOUBLE_EQ(AggregateCosts(s, c), 10);
  s.aggregate = Aggregate::kCvar;
  s.level = 0.8;  // mean of the worst 20 %: 9 and 10
  EXPECT_DOUBLE_EQ(AggregateCosts(s, c), 9.5);
  s.level = 0.0;
  EXPECT_DOUBLE_EQ(AggregateCosts(s, c), 5.5);
  s.aggregate = Aggregate::kQuantile;
  s.level = 0.5;
  EXPECT_DOUBLE_EQ(AggregateCosts(s, c), 5.5);
  s.level = 1.0;
  EXPECT_DOUBLE_EQ(AggregateCosts(s, c), 10);
}

TEST(ObjectiveTest, SpecParsingAndErrors) {
  const ObjectiveSpec s = ParseObjectiveSpec("cvar:0.9,chattering=0.01,tail_rms=500");
  EXPECT_EQ(s.aggregate, Aggregate::kCvar);
  EXPECT_DOUBLE_EQ(s.level, 0.9);
  EXPECT_DOUBLE_EQ(s.weights[MetricIndex("chattering")], 0.01);
  EXPECT_DOUBLE_EQ(s.weights[MetricIndex("ise")], 10.0);  // untouched default
  EXPECT_EQ(ParseObjectiveSpec(s.Text()).Text(), s.Text());
  for (const char* bad : {"", "median", "cvar:", "cvar:1.5", "quantile:x", "mean,foo=1", "mean,ise",
                          "mean,ise=-1", "worst,ise=abc"})
    EXPECT_THROW(ParseObjectiveSpec(bad), std::invalid_argument) << bad;
}

TEST(ObjectiveTest, DivergedMembersCostALargeFiniteAmount) {
  ObjectiveSpec s;
  RunMetrics ok;
  ok.tail_rms = 0.001;
  ok.ise = 0.1;
  ok.chattering = 100;
  ok.convergence = 4;
  ok.effort = 1e4;
  ok.converged = true;
  EXPECT_NEAR(MemberCost(s, ok), 1000 * 0.001 + 10 * 0.1 + 1e-3 * 100 + 0.1 * 4 + 1e-5 * 1e4, 1e-12);
  RunMetrics early = ok, late = ok;
  early.diverged = late.diverged = true;
  early.requested_steps = late.requested_steps = 1000;
  early.steps = 100;
  late.steps = 900;
  EXPECT_TRUE(std::isfinite(MemberCost(s, early)));
  EXPECT_GT(MemberCost(s, early), MemberCost(s, late));
  EXPECT_GE(MemberCost(s, late), s.divergence_penalty);
  s.SetWorstLimit(MetricIndex("torque_peak"), 100);
  ok.torque_peak = 150;
  const Score sc = ScoreEnsemble(s, {ok, ok});
  ASSERT_EQ(sc.constraints.size(), 1u);
  EXPECT_NEAR(sc.constraints[0], 0.5, 1e-12);
  EXPECT_NEAR(sc.penalised - sc.cost, s.constraint_penalty * 0.5, 1e-9);
}

// A scored set that breaks a bound it was tuned under is named with the
// bound, the value reached and the excess; one within rounding (1e-9
// relative) holds, so a set exactly at its limit is not flagged.
TEST(ObjectiveTest, BrokenBoundsNameTheBoundTheValueAndTheExcess) {
  ObjectiveSpec s;
  s.SetWorstLimit(MetricIndex("chattering"), 2205);
  RunMetrics member;
  member.converged = true;
  member.chattering = 2518;
  Score sc = ScoreEnsemble(s, {member});
  std::vector<std::string> broken = BrokenBounds(sc, s);
  ASSERT_EQ(broken.size(), 1u);
  EXPECT_NE(broken[0].find("chattering"), std::string::npos) << broken[0];
  EXPECT_NE(broken[0].find("reached 2518"), std::string::npos) << broken[0];
  EXPECT_NE(broken[0].find("14.19"), std::string::npos) << broken[0];
  EXPECT_NE(broken[0].find("% over"), std::string::npos) << broken[0];
  member.chattering = 2205 * (1 + 1e-12);
  EXPECT_TRUE(BrokenBounds(ScoreEnsemble(s, {member}), s).empty());
  member.chattering = 1000;
  EXPECT_TRUE(BrokenBounds(ScoreEnsemble(s, {member}), s).empty());
}

// The corners of the search box, where a fraction is exactly 0 or 1 and a
// log-scaled variable sits at its bound, decode to sets that satisfy their
// law's rules exactly (k_min <= k_init <= k_max with no ulp over), and
// decoding is the tool's own: it never throws for a point of the box.
TEST(ParameterMapTest, TheCornersOfTheBoxDecodeToValidSets) {
  TuningSpace space;
  space.Set("k_min", 0, Bound::Range(1.41179, 3.0));
  space.Set("k_max", 0, Bound::Range(2.0, 3.96388));
  const ParameterMap map(space);
  const std::size_t n = map.size();
  ASSERT_LE(n, 16u);
  for (std::uint32_t corner = 0; corner < (1u << n); ++corner) {
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = (corner >> i) & 1u ? map.upper()[i] : map.lower()[i];
    ControllerConfig c;
    ASSERT_NO_THROW(c = map.Decode(x, ControllerConfig{})) << "corner " << corner;
    const AsmcLaw& a = c.law<AsmcLaw>();
    for (int ch = 0; ch < 2; ++ch) {
      ASSERT_LE(a.k_min[ch], a.k_init[ch]) << "corner " << corner;
      ASSERT_LE(a.k_init[ch], a.k_max[ch]) << "corner " << corner;
    }
    ASSERT_TRUE(c.Validate().empty()) << c.Validate();
  }
}

TEST(ValidationTest, FailureBoundMatchesTheBinomialTail) {
  // k = 0: (1 - eps)^N = beta.
  const double e0 = FailureProbabilityBound(200, 0, 1e-3);
  EXPECT_NEAR(std::pow(1 - e0, 200), 1e-3, 1e-12);
  EXPECT_LE(e0, std::log(1e3) / 200);
  // k = 3: P[Bin(500, eps) <= 3] = beta at the bound.
  const double e3 = FailureProbabilityBound(500, 3, 1e-3);
  double cdf = 0;
  for (int i = 0; i <= 3; ++i)
    cdf += std::exp(std::lgamma(501) - std::lgamma(i + 1) - std::lgamma(501 - i) + i * std::log(e3) +
                    (500 - i) * std::log1p(-e3));
  EXPECT_NEAR(cdf, 1e-3, 1e-8);
  EXPECT_GT(e3, e0 * 200 / 500);
  EXPECT_EQ(FailureProbabilityBound(10, 10, 1e-3), 1.0);
}

TEST(ValidationTest, Summaries) {
  const Stats s = Summarise({4, 1, 3, 2, 10});
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.worst, 10.0);
  EXPECT_DOUBLE_EQ(s.p90, 4 + 0.6 * 6);
}

/// A short paper-infinity job that runs in about a second.
Scenario ShortPaper() {
  Scenario sc;  // paper plant and gains, infinity, Lambda = I
  sc.simulation.duration = 8.0;
  return sc;
}

TuneOptions SmallJob(int budget, const std::string& algorithm = "default") {
  TuneOptions o;
  o.members = 3;
  o.search.seed = 11;
  o.search.budget = budget;
  o.search.algorithm = algorithm;
  o.threads = 1;
  return o;
}

TEST(TunerTest, BeatsThePaperGainsAndRandomSearchOnTheSameBudget) {
  const Scenario sc = ShortPaper();
  Tuner tuned(sc, SmallJob(150));
  const TuneSummary best = tuned.Run();
  Tuner random(sc, SmallJob(150, "RANDOM"));
  const TuneSummary rnd = random.Run();
  // The paper's gains (with the switching of the tuned space) are the start.
  EXPECT_LT(best.best_score.penalised, best.start_score.penalised);
  EXPECT_LT(best.best_score.penalised, rnd.best_score.penalised);
  // And against the paper's own sign law, scored on the same members.
  Scenario paper = sc;
  const Score paper_score = ScoreEnsemble(ObjectiveSpec{}, EvaluateEnsemble(paper, tuned.members(), 1));
  EXPECT_LT(best.best_score.penalised, 0.1 * paper_score.penalised);
  EXPECT_EQ(best.search.evaluations, 150);
  EXPECT_GT(best.StepsPerSecond(), 0.0);
}

// Every law tunes from a scenario that runs the paper's ASMC: the start
// point is the law's own values in the scenario, and tuning improves on it.
TEST(TunerTest, EveryLawTunesFromAScenarioThatRunsAnother) {
  const Scenario sc = ShortPaper();
  ASSERT_EQ(sc.controller.type, "asmc");
  Laws::ForEach([&](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    TuneOptions o = SmallJob(30);
    o.space.type = L::kNames[0];
    Tuner tuner(sc, o);
    const ParameterMap map(o.space);
    ControllerConfig own = sc.controller;
    own.type = o.space.type;
    EXPECT_EQ(tuner.StartPoint(), map.Encode(own)) << o.space.type;
    const TuneSummary r = tuner.Run();
    EXPECT_EQ(r.best.type, o.space.type);
    EXPECT_LE(r.best_score.penalised, r.start_score.penalised) << o.space.type;
    EXPECT_TRUE(std::isfinite(r.best_score.penalised)) << o.space.type;
  });
}

TEST(TunerTest, SameSeedSameResultWithOneAndTwoThreads) {
  const Scenario sc = ShortPaper();
  TuneOptions o = SmallJob(40);
  o.threads = 1;
  const TuneSummary a = Tuner(sc, o).Run();
  o.threads = 2;
  const TuneSummary b = Tuner(sc, o).Run();
  EXPECT_EQ(a.search.best_x, b.search.best_x);
  EXPECT_EQ(a.best_score.penalised, b.best_score.penalised);
  ASSERT_EQ(a.search.records.size(), b.search.records.size());
  for (std::size_t k = 0; k < a.search.records.size(); ++k)
    EXPECT_EQ(a.search.records[k].value.cost, b.search.records[k].value.cost);
}

TEST(TunerTest, ResumeAfterAForcedStopReachesTheSamePoint) {
  const Scenario sc = ShortPaper();
  const TuneOptions o = SmallJob(60);
  const TuneSummary full = Tuner(sc, o).Run();
  std::atomic<bool> stop{false};
  Tuner first(sc, o);
  first.stop_flag = &stop;
  first.on_evaluation = [&](const EvalRecord&, const SearchResult& r) {
    if (r.evaluations == 25) stop = true;
  };
  const TuneSummary part = first.Run();
  ASSERT_TRUE(part.search.interrupted);
  const TuneSummary resumed = Tuner(sc, o).Run(part.search.records);
  EXPECT_EQ(resumed.search.replayed, 25);
  EXPECT_EQ(resumed.search.best_x, full.search.best_x);
  EXPECT_EQ(resumed.best_score.penalised, full.best_score.penalised);
}

TEST(TunerTest, ADivergingMemberDoesNotStopTheJob) {
  Scenario sc = ShortPaper();
  sc.simulation.torque_limit = 2.0;  // too weak to follow: members diverge past the bound
  sc.simulation.divergence_bound = 0.6;
  Tuner tuner(sc, SmallJob(10));
  const TuneSummary s = tuner.Run();
  EXPECT_EQ(s.search.evaluations, 10);
  EXPECT_GT(s.best_score.diverged, 0);
  EXPECT_TRUE(std::isfinite(s.best_score.penalised));
  EXPECT_GE(s.best_score.penalised, ObjectiveSpec{}.divergence_penalty * s.best_score.diverged / s.members);
}

}  // namespace
}  // namespace asmc::tuning

namespace asmc::tuning {
namespace {

/// The paper's infinity for 6 s with sat (w = 0.1 m/s) and 1 mm of position
/// noise: short runs where the laws differ.
Scenario ShortSatInfinity() {
  Scenario sc = PaperScenario(TrajectoryType::kInfinity);
  sc.simulation.duration = 6.0;
  sc.controller.switching = Switching::kSat;
  sc.controller.width = 0.1;
  sc.simulation.noise.position = 1e-3;
  return sc;
}

// A law embeds the law it contains: the embedded controller, through the
// tuner's map and back, runs the contained law's loop on every member (the
// same metrics, to rounding of the decision vector), and a search seeded
// with it can only end at that cost or lower.
TEST(NestedLawTest, EmbeddedOptimaRunTheContainedLawAndSeedTheSearch) {
  Scenario sc = ShortSatInfinity();
  // Every law of the registry that declares a contained law (kContains).
  std::vector<std::string> outers;
  Laws::ForEach([&outers](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    for (const char* n : L::kNames)
      if (L::kContains != nullptr) outers.emplace_back(n);
  });
  EXPECT_EQ(std::count(outers.begin(), outers.end(), "asmc"), 1);
  EXPECT_EQ(std::count(outers.begin(), outers.end(), "adaptive-super-twisting"), 1);
  // --controller auto tunes each after the law it contains.
  const std::vector<std::string> autos = AutoCandidates();
  for (std::size_t j = 0; j < autos.size(); ++j) {
    const std::string inner = NestedLaw(autos[j]);
    if (inner.empty()) continue;
    const auto at = std::find(autos.begin(), autos.end(), inner);
    EXPECT_TRUE(at != autos.end() && at < autos.begin() + static_cast<std::ptrdiff_t>(j)) << autos[j];
  }
  EXPECT_EQ(std::count(autos.begin(), autos.end(), "asmc-projected"), 0);
  for (const std::string& outer : outers) {
    const std::string inner = NestedLaw(outer);
    ASSERT_TRUE(IsLawName(inner)) << outer << " contains '" << inner << "'";
    ControllerConfig c = sc.controller;
    c.type = inner;
    // Channel 1 above the range of k_min (1-40): the map keeps k_init all the same.
    if (inner == "smc") c.law<SmcLaw>().k = {45.4, 23.0};
    TuneOptions o;
    o.members = 6;
    o.search.budget = 12;
    o.space.switching = Switching::kSat;
    Scenario in = sc;
    in.controller = c;
    Tuner inner_tuner(in, OptionsForLaw(o, inner));
    const std::vector<RunMetrics> inner_runs = inner_tuner.RunsOf(c);
    Scenario out = sc;
    out.controller.type = outer;
    Tuner tuner(out, OptionsForLaw(o, outer));
    const ControllerConfig embedded = EmbedNested(c, outer, o.space.gain_gap);
    const ControllerConfig decoded = tuner.map().Decode(tuner.map().Encode(embedded), out.controller);
    const std::vector<RunMetrics> runs = tuner.RunsOf(decoded);
    ASSERT_EQ(runs.size(), inner_runs.size());
    for (std::size_t m = 0; m < runs.size(); ++m) {
      EXPECT_NEAR(runs[m].tail_rms, inner_runs[m].tail_rms, 1e-9 * inner_runs[m].tail_rms) << outer;
      EXPECT_NEAR(runs[m].effort, inner_runs[m].effort, 1e-9 * inner_runs[m].effort) << outer;
    }
    const double seed_cost = ScoreEnsemble(o.objective, runs).penalised;
    tuner.AddSeed(embedded);
    const TuneSummary s = tuner.Run();
    EXPECT_NEAR(s.search.records.front().value.penalised, seed_cost, 1e-12 * seed_cost) << outer;
    EXPECT_LE(s.best_score.penalised, seed_cost) << outer;
  }
  EXPECT_EQ(NestedLaw("smc"), "");
  EXPECT_EQ(NestedLaw("super-twisting"), "");
  EXPECT_THROW(EmbedNested(sc.controller, "smc", 0.5), InternalError);
}

// The recommendation on held-out members: a law that runs its contained
// law's loop (adaptation embedded off) is no better on any member, so the
// simpler law is recommended; a fixed-gain law detuned far from the
// paper's gains loses to the adaptive one by more than the margin on every
// member, and then the adaptive law is recommended, with the pair's figures.
TEST(RecommendTest, TheSimplerLawUnlessTheOtherIsBetterByTheMarginAndSignificantly) {
  Scenario sc = ShortSatInfinity();
  TuneOptions o;
  o.space.switching = Switching::kSat;
  auto candidates = [&](const ControllerConfig& smc, const ControllerConfig& asmc) {
    CandidateResult r;
    for (const ControllerConfig* c : {&smc, &asmc}) {
      Candidate cand;
      cand.law = c->type;
      cand.tune.best = *c;
      cand.tune.best_runs.resize(1);
      cand.tune.members = 6;
      r.candidates.push_back(cand);
    }
    r.chosen = 1;
    r.lowest_tuning = 1;
    return r;
  };
  ControllerConfig smc = sc.controller;
  smc.type = "smc";
  smc.law<SmcLaw>().k = {30.0, 30.0};
  RecommendRule rule;
  rule.members = 24;
  rule.resamples = 400;
  CandidateResult same = candidates(smc, EmbedNested(smc, "asmc", o.space.gain_gap));
  RecommendOnHeldOut(sc, o, rule, &same, {});
  ASSERT_TRUE(same.held_out);
  EXPECT_EQ(same.candidates[static_cast<std::size_t>(same.chosen)].law, "smc") << same.reason;
  ASSERT_EQ(same.comparisons.size(), 1u);
  const LawComparison& c = same.comparisons[0];
  EXPECT_TRUE(c.contains);
  EXPECT_FALSE(c.decisive);
  EXPECT_NEAR(c.difference, 0.0, 1e-6);
  EXPECT_EQ(same.held_out_scores[0].member_costs.size(), 24u);
  EXPECT_NE(same.reason.find("on the 6 tuning members asmc was lowest"), std::string::npos) << same.reason;

  ControllerConfig weak = smc;
  weak.law<SmcLaw>().k = {0.5, 0.5};
  CandidateResult better = candidates(weak, sc.controller);  // the paper's ASMC
  RecommendOnHeldOut(sc, o, rule, &better, {});
  EXPECT_EQ(better.candidates[static_cast<std::size_t>(better.chosen)].law, "asmc") << better.reason;
  const LawComparison& d = better.comparisons[0];
  EXPECT_TRUE(d.other_lower);
  EXPECT_TRUE(d.decisive);
  EXPECT_GT(d.difference, rule.margin);
  EXPECT_GT(d.interval.low, 0.0);
  EXPECT_LT(d.p_holm, 1e-4);
  // The same, with a margin no difference can reach: the simpler law.
  rule.margin = 0.5;
  better = candidates(weak, sc.controller);
  RecommendOnHeldOut(sc, o, rule, &better, {});
  if (better.comparisons[0].difference < 0.5) {
    EXPECT_EQ(better.candidates[static_cast<std::size_t>(better.chosen)].law, "smc") << better.reason;
  }
  rule.members = 5;
  EXPECT_THROW(RecommendOnHeldOut(sc, o, rule, &better, {}), std::invalid_argument);
}

// An identified robot whose Coulomb friction on wheel 1 is known only to
// within a range that reaches past the torque limit: members drawn high
// cannot move that wheel. The tuner names that range as what fails, from
// the members run again with F_s1 held at its estimate.
TEST(TunerTest, NamesTheIdentifiedRangeThatKeepsTheSetFromPassing) {
  Scenario sc = ShortPaper();
  sc.simulation.torque_limit = 20.0;
  GaussianUncertainty& g = sc.ensemble.gaussian;
  g.names = {"F_v1", "F_s1"};
  g.mean = {0.5, 1.0};
  g.source = "robot.params.json";
  auto with_sd = [&](double sd) {
    g.covariance = {0.01, 0.0, 0.0, sd * sd};
    TuneOptions o = SmallJob(20);
    o.members = 8;
    return Tuner(sc, o).Run();
  };
  const TuneSummary wide = with_sd(25.0);
  ASSERT_GT(wide.best_score.failures, 0);
  std::string blame;
  for (const std::string& f : wide.findings)
    if (f.find("held at its estimate") != std::string::npos) blame = f;
  EXPECT_NE(blame.find("with F_s1 held at its estimate 1 "), std::string::npos) << blame;
  EXPECT_NE(blame.find("the range of F_s1 is what keeps this gain set from passing"), std::string::npos) << blame;
  // Known to within 0.01 N m: nothing fails, and nothing is named.
  const TuneSummary narrow = with_sd(0.01);
  EXPECT_EQ(narrow.best_score.failures, 0);
  for (const std::string& f : narrow.findings) EXPECT_EQ(f.find("held at its estimate"), std::string::npos) << f;
  // A torque limit below what the reference needs: the estimated robot
  // itself fails, whatever its ranges, and the finding says so.
  sc.simulation.torque_limit = 0.2;
  const TuneSummary starved = with_sd(0.01);
  ASSERT_GT(starved.best_score.failures, 0);
  blame.clear();
  for (const std::string& f : starved.findings)
    if (f.find("held at its estimate") != std::string::npos) blame = f;
  EXPECT_NE(blame.find("with every drawn parameter held at its estimate it still fails " +
                       std::to_string(starved.best_score.failures) + ": the estimated robot itself"),
            std::string::npos)
      << blame;
}

}  // namespace
}  // namespace asmc::tuning

// --- The paired comparison behind --controller auto ------------------------

// The exact signed-rank null: all n differences positive has probability
// 2^-n; the sum of ranks of n = 5 differences with ranks 1..5 positive
// except rank 1 is P(W+ >= 14) = 2/32 (subsets {2,3,4,5} and {1,2,3,4,5}).
TEST(PairedTest, SignedRankExactTailsMatchTheSubsetCounts) {
  std::vector<double> d(10);
  for (int i = 0; i < 10; ++i) d[static_cast<std::size_t>(i)] = 0.1 * (i + 1);
  auto t = asmc::tuning::WilcoxonSignedRank(d);
  EXPECT_TRUE(t.exact);
  EXPECT_EQ(t.n, 10);
  EXPECT_DOUBLE_EQ(t.statistic, 55.0);
  EXPECT_DOUBLE_EQ(t.p_value, std::ldexp(1.0, -10));
  t = asmc::tuning::WilcoxonSignedRank({-0.1, 0.2, 0.3, 0.4, 0.5, 0.0});  // the zero is dropped
  EXPECT_EQ(t.n, 5);
  EXPECT_DOUBLE_EQ(t.statistic, 14.0);
  EXPECT_DOUBLE_EQ(t.p_value, 2.0 / 32.0);
  // All negative: the one-sided p of "tends to be positive" is 1.
  EXPECT_DOUBLE_EQ(asmc::tuning::WilcoxonSignedRank({-1, -2, -3}).p_value, 1.0);
  EXPECT_DOUBLE_EQ(asmc::tuning::WilcoxonSignedRank({0.0, 0.0}).p_value, 1.0);
  EXPECT_THROW(asmc::tuning::WilcoxonSignedRank({1.0, std::nan("")}), std::invalid_argument);
}

// Under the null (differences symmetric about 0) the p-values are uniform:
// the test rejects at 5 % in about 5 % of samples, for the exact and the
// normal branches; a shift of half a standard deviation is found nearly
// always at n = 200.
TEST(PairedTest, SignedRankHoldsItsLevelAndFindsAShift) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int n : {20, 200}) {
    int rejected = 0, found = 0;
    const int trials = 2000;
    for (int k = 0; k < trials; ++k) {
      std::vector<double> d(static_cast<std::size_t>(n)), s(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) {
        d[static_cast<std::size_t>(i)] = noise(rng);
        s[static_cast<std::size_t>(i)] = noise(rng) + 0.5;
      }
      rejected += asmc::tuning::WilcoxonSignedRank(d).p_value < 0.05;
      found += asmc::tuning::WilcoxonSignedRank(s).p_value < 0.05;
    }
    // Binomial(2000, 0.05): sd 9.7, so [60, 140] is beyond 4 sd.
    EXPECT_GE(rejected, 60) << n;
    EXPECT_LE(rejected, 140) << n;
    if (n == 200) {
      EXPECT_GE(found, trials - 5);
    }
  }
}

TEST(PairedTest, HolmAdjustsStepDownAndKeepsTheOrder) {
  const std::vector<double> adj = asmc::tuning::HolmAdjust({0.04, 0.01, 0.03, 0.5});
  // Sorted 0.01, 0.03, 0.04, 0.5 -> 0.04, 0.09, max(0.09, 0.08) = 0.09, 0.5.
  ASSERT_EQ(adj.size(), 4u);
  EXPECT_DOUBLE_EQ(adj[1], 0.04);
  EXPECT_DOUBLE_EQ(adj[2], 0.09);
  EXPECT_DOUBLE_EQ(adj[0], 0.09);
  EXPECT_DOUBLE_EQ(adj[3], 0.5);
}

// The bootstrap interval of a mean difference covers the truth in about
// 95 % of samples and shrinks as 1/sqrt(n).
TEST(PairedTest, BootstrapIntervalCoversTheMeanDifference) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  int covered = 0;
  const int trials = 200, n = 100;
  double width = 0.0;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> a(n), b(n);
    for (int i = 0; i < n; ++i) {
      const double common = 5.0 * noise(rng);  // the member: shared, cancels in the pair
      a[static_cast<std::size_t>(i)] = common + noise(rng) + 0.3;
      b[static_cast<std::size_t>(i)] = common + noise(rng);
    }
    const auto iv = asmc::tuning::PairedBootstrap(
        n,
        [&](const std::vector<int>& idx) {
          double s = 0.0;
          for (int i : idx) s += a[static_cast<std::size_t>(i)] - b[static_cast<std::size_t>(i)];
          return s / static_cast<double>(idx.size());
        },
        500, 0.95, static_cast<std::uint64_t>(k));
    covered += iv.low <= 0.3 && 0.3 <= iv.high;
    width += iv.high - iv.low;
  }
  EXPECT_GE(covered, 180);  // 95 % of 200 is 190, sd 3.1
  EXPECT_LE(covered, 199);
  // The paired difference's sd is sqrt(2): width 2 * 1.96 * sqrt(2 / 100) = 0.55.
  EXPECT_NEAR(width / trials, 0.55, 0.06);
}
