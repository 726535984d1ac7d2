// Field-robust tuning: the adversary finds a known worst corner, enlargement
// never makes the worst case worse, the failure criteria count chattering,
// the boundary-layer slope predicts the sampled-data limit, and the
// trade-off front is a front.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/scenario.h"
#include "tuning/robust.h"
#include "tuning/stress.h"
#include "tuning/tuner.h"

namespace asmc::tuning {
namespace {

Scenario Short(double duration) {
  Scenario sc;
  sc.simulation.duration = duration;
  sc.controller.switching = Switching::kSat;
  sc.controller.width = 0.05;
  return sc;
}

// The effort of a run rises with every mass, inertia and friction of the
// plant (the controller knows only the nominal model), so the worst member
// of the box is its upper corner.
TEST(StressTest, TheAdversaryFindsTheKnownWorstCornerOfAMonotoneCost) {
  Scenario sc = Short(4.0);
  ObjectiveSpec effort;
  effort.weights.fill(0.0);
  effort.weights[MetricIndex("effort")] = 1.0;
  StressOptions o;
  o.search.budget = 250;
  o.sampled = 40;
  Adversary adversary(sc, effort, o);
  // The cost is monotone along every axis of the box here: check it at the
  // corner against a step inwards on each axis.
  EnsembleMember corner;
  corner.plant = sc.plant;
  corner.plant.m_c = 188, corner.plant.I_zzc = 13.218, corner.plant.I_yy = 0.278;
  corner.plant.F_v = {1, 1}, corner.plant.F_s = {2, 2};
  const double top = adversary.Score(corner).cost;
  EnsembleMember inside = corner;
  inside.plant.m_c = 150;
  EXPECT_LT(adversary.Score(inside).cost, top);
  inside = corner;
  inside.plant.F_s = {1, 1};
  EXPECT_LT(adversary.Score(inside).cost, top);

  const StressResult r = adversary.Run();
  const PlatformParams& w = r.worst.member.plant;
  EXPECT_GT(w.m_c, 0.97 * 188);
  EXPECT_GT(w.I_yy, 0.97 * 0.278);
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(w.F_v[i], 0.9);
    EXPECT_GT(w.F_s[i], 1.9);
  }
  EXPECT_GE(r.worst.cost, 0.98 * top);
  EXPECT_LE(r.worst.cost, top * (1 + 1e-9));
  // It beats the worst of the sample, which it started from.
  EXPECT_GE(r.worst.cost, r.sampled_worst.cost);
  EXPECT_GE(r.Ratio(), 1.0);
}

TEST(StressTest, AScenarioWithoutABoxIsRefused) {
  Scenario sc = Short(1.0);
  sc.ensemble.box.ranges = {{"m_c", {150, 150}}, {"I_zzc", {10, 10}}, {"I_yy", {0.2, 0.2}}, {"F_v", {0.5, 0.5}}, {"F_s", {1, 1}}};
  EXPECT_THROW(Adversary(sc, ObjectiveSpec{}, StressOptions{}), std::invalid_argument);
  sc.ensemble = EnsembleSpec{};
  sc.ensemble.gaussian.names = {"m_c"};
  sc.ensemble.gaussian.mean = {150};
  sc.ensemble.gaussian.covariance = {4};
  EXPECT_THROW(Adversary(sc, ObjectiveSpec{}, StressOptions{}), std::invalid_argument);
}

// Enlargement: every accepted round's worst case (adversary and members)
// is at most the previous one, and the gains returned are those of the
// last accepted round.
TEST(AdversarialTest, EnlargementNeverMakesTheWorstCaseWorse) {
  Scenario sc = Short(3.0);
  sc.simulation.noise.position = 1e-3;
  sc.simulation.delay = true;
  sc.ensemble.control_period = {1e-3, 4e-3};
  TuneOptions o;
  o.members = 6;
  o.search.budget = 60;
  o.threads = 2;
  AdversarialOptions adv;
  adv.rounds = 3;
  adv.margin = 0.0;  // enlarge whenever the adversary finds anything worse
  adv.stress.search.budget = 40;
  adv.stress.sampled = 16;
  const AdversarialResult r = TuneAdversarially(sc, o, adv, JobHooks{});
  ASSERT_GE(r.rounds.size(), 1u);
  double last = std::numeric_limits<double>::infinity();
  int accepted = -1;
  for (std::size_t k = 0; k < r.rounds.size(); ++k) {
    const auto& round = r.rounds[k];
    // The members of round k: the drawn ones and one per earlier round.
    EXPECT_EQ(round.tune.members, 6 + static_cast<int>(k));
    EXPECT_GE(round.worst, round.members_worst);
    EXPECT_GE(round.worst, round.stress.worst.cost);
    if (round.accepted) {
      EXPECT_LE(round.worst, last);
      last = round.worst;
      accepted = static_cast<int>(k);
    }
  }
  EXPECT_EQ(r.chosen, accepted);
  EXPECT_LE(r.rounds[static_cast<std::size_t>(r.chosen)].worst, r.rounds[0].worst);
  EXPECT_EQ(r.added.size() + 1 >= r.rounds.size(), true);
}

TEST(CriteriaTest, AChatteringSetFailsAndASmoothOneDoesNot) {
  Scenario sc = Short(6.0);
  FailureCriteria c;
  c.max[MetricIndex("chattering")] = 1e4;
  c.max[MetricIndex("torque_rms")] = 30;
  EnsembleSpec spec;
  spec.size = 4;
  const auto members = DrawEnsemble(sc.plant, spec);
  const auto smooth = EvaluateEnsemble(sc, members, 1);
  sc.controller.switching = Switching::kSign;
  const auto sign = EvaluateEnsemble(sc, members, 1);
  for (std::size_t i = 0; i < members.size(); ++i) {
    EXPECT_FALSE(c.Fails(smooth[i])) << c.Why(smooth[i]);
    EXPECT_LT(c.Margin(smooth[i]), 1.0);
    EXPECT_TRUE(c.Fails(sign[i]));
    EXPECT_EQ(c.Why(sign[i]).rfind("chattering", 0), 0u) << c.Why(sign[i]);  // the most exceeded limit
    EXPECT_GT(c.Margin(sign[i]), 10.0);  // 5e5 N m/s against 1e4
  }
  // With the tail criterion alone the paper's law passes: the certificate
  // that did not count chattering.
  FailureCriteria old;
  old.max.fill(INFINITY);
  old.max[kTailMax] = 0.01;
  for (const auto& m : sign) EXPECT_FALSE(old.Fails(m));
  // A diverged member always fails, and more so the earlier it stopped.
  RunMetrics d;
  d.diverged = true;
  d.requested_steps = 100;
  d.steps = 90;
  RunMetrics early = d;
  early.steps = 10;
  EXPECT_TRUE(old.Fails(d));
  EXPECT_GT(old.Margin(early), old.Margin(d));
}

// Inside the boundary layer s_{n+1} = (1 - a) s_n with a = k Ts rho / w:
// below a = 2 (no delay) the layer holds and the torque is smooth; above it
// s alternates in sign every sample. With a one-sample delay the limit is 1.
TEST(LayerSlopeTest, TheSlopePredictsTheSampledDataLimit) {
  for (const bool delay : {false, true}) {
    const double limit = delay ? 1.0 : 2.0;
    for (const double a : {0.6 * limit, 0.9 * limit, 1.1 * limit, 1.4 * limit}) {
      Scenario sc = Short(6.0);
      sc.plant = sc.nominal;  // rho = 1
      sc.plant.F_s = {0.5, 0.5};
      sc.simulation.delay = delay;
      sc.controller.type = "smc";
      sc.controller.law<SmcLaw>().k = {20, 20};
      sc.controller.width = 20 * 1e-3 / a;
      const RunResult r = RunScenario(sc);
      EXPECT_NEAR(r.metrics.layer_slope, a, 1e-9);
      // Hundreds of N m/s inside the limit, 1e5 and more beyond it.
      if (a < limit)
        EXPECT_LT(r.metrics.chattering, 1000.0) << "slope " << a << " delay " << delay;
      else
        EXPECT_GT(r.metrics.chattering, 1e5) << "slope " << a << " delay " << delay;
    }
  }
  // A lighter plant than the nominal model raises the slope by rho.
  Scenario sc = Short(0.5);
  sc.plant = sc.nominal;
  const double nominal = RunScenario(sc).metrics.layer_slope;
  sc.plant.m_c *= 0.8, sc.plant.I_zzc *= 0.8, sc.plant.I_yy *= 0.8, sc.plant.m_w *= 0.8, sc.plant.I_zzw *= 0.8;
  EXPECT_NEAR(RunScenario(sc).metrics.layer_slope, nominal / 0.8, 1e-9 * nominal);
  sc.controller.switching = Switching::kSign;
  EXPECT_TRUE(std::isinf(RunScenario(sc).metrics.layer_slope));
}

// The front: its ends minimise one metric each, no point is dominated by
// another, the knee is one of its points, and each point names its search.
TEST(ParetoTest, TheFrontRunsBetweenItsEndsWithoutDominatedPoints) {
  Scenario sc = Short(3.0);
  sc.simulation.noise.position = 2e-3;
  TuneOptions o;
  o.members = 4;
  o.search.budget = 80;
  o.threads = 2;
  ParetoOptions p;
  p.a = MetricIndex("tail_rms");
  p.b = MetricIndex("chattering");
  p.points = 4;
  const ParetoResult r = TradeOffFront(sc, o, p, JobHooks{});
  ASSERT_GE(r.points.size(), 2u);
  for (std::size_t k = 1; k < r.points.size(); ++k) EXPECT_LE(r.points[k - 1].b, r.points[k].b);
  for (const auto& x : r.points) {
    if (x.dominated) continue;
    for (const auto& y : r.points)
      EXPECT_FALSE(&x != &y && y.a <= x.a && y.b <= x.b && (y.a < x.a || y.b < x.b));
  }
  ASSERT_GE(r.knee, 0);
  EXPECT_FALSE(r.points[static_cast<std::size_t>(r.knee)].dominated);
  // The a end has the largest b and the b end the smallest among the ends.
  EXPECT_GE(r.points.back().b, r.points.front().b);
  // Every point names the search that made it: 0 the a end, 1 the b end,
  // then the bounded ones.
  std::vector<int> searches;
  for (const auto& x : r.points) {
    searches.push_back(x.search);
    EXPECT_EQ(std::isfinite(x.level), x.search >= 2) << x.search;
  }
  std::sort(searches.begin(), searches.end());
  for (std::size_t k = 0; k < searches.size(); ++k) EXPECT_EQ(searches[k], static_cast<int>(k));
}

// A point that repeats another (its bound did not bind) is marked and never
// the knee; a dominated point is not a repeat.
TEST(ParetoTest, RepeatedPointsAreMarkedAndNeverTheKnee) {
  // Synthetic points: (a, b) = (3, 1), (1, 3), (1.5, 1.5), and (1.5, 1.5) again.
  auto point = [](double a, double b, int search) {
    ParetoPoint q;
    q.a = a;
    q.b = b;
    q.search = search;
    return q;
  };
  ParetoResult f;
  FinishFront(f, {point(1, 3, 0), point(3, 1, 1), point(1.5, 1.5, 2), point(1.5, 1.5, 3)});
  ASSERT_EQ(f.points.size(), 4u);
  EXPECT_EQ(f.points[0].search, 1);  // by increasing b
  EXPECT_EQ(f.points[1].search, 2);
  EXPECT_EQ(f.points[1].repeats, -1);
  EXPECT_EQ(f.points[2].search, 3);
  EXPECT_EQ(f.points[2].repeats, 1);
  EXPECT_FALSE(f.points[2].dominated);
  EXPECT_EQ(f.points[3].search, 0);
  EXPECT_EQ(f.knee, 1);  // the bend, not its repeat
  // A dominated point is not a repeat: (2, 2) lies behind (1.5, 1.5).
  ParetoResult g;
  FinishFront(g, {point(1, 3, 0), point(3, 1, 1), point(1.5, 1.5, 2), point(2, 2, 3)});
  EXPECT_TRUE(g.points[2].dominated);
  EXPECT_EQ(g.points[2].repeats, -1);
}

TEST(TunerTest, FindingsNameBoundsAdaptationAndThePeakFromTheInitialError) {
  Scenario sc = Short(3.0);
  TuneOptions o;
  o.members = 3;
  o.search.budget = 30;
  o.space.Set("gamma", 0, Bound::Fixed(0.0));
  Tuner tuner(sc, o);
  TuneSummary s = tuner.Run();
  bool off = false, peak = false;
  for (const std::string& f : s.findings) {
    off = off || f.find("channel 1: adaptation is effectively off") != std::string::npos;
    peak = peak || f.find("set by the initial error") != std::string::npos;
  }
  EXPECT_TRUE(off);   // gamma1 fixed at 0
  EXPECT_TRUE(peak);  // the start is 0.5 m off the path
  // A variable placed at its bound is flagged.
  s.variables = tuner.map().Report([&] {
    ControllerConfig c = s.best;
    c.lambda[1] = 5.0;
    return c;
  }());
  const auto f = TuningFindings(s, sc, o.objective);
  EXPECT_NE(std::find_if(f.begin(), f.end(),
                         [](const std::string& x) { return x.rfind("lambda2 = 5 1/s sits at its upper bound", 0) == 0; }),
            f.end());
}

}  // namespace
}  // namespace asmc::tuning
