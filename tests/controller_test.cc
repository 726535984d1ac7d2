#include "core/controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/simulator.h"

namespace asmc {
namespace {

/// The adaptation variable of an ASMC controller's state.
double* Mu(ControllerState& st) { return std::get<AsmcLaw::State<double>>(st.law).mu; }

TEST(ControllerTest, SwitchingFunctions) {
  EXPECT_EQ(SwitchingFunction(Switching::kSign, 0.1, 0.003), 1.0);
  EXPECT_EQ(SwitchingFunction(Switching::kSign, 0.1, -2.0), -1.0);
  EXPECT_EQ(SwitchingFunction(Switching::kSign, 0.1, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(SwitchingFunction(Switching::kSat, 0.1, 0.05), 0.5);
  EXPECT_EQ(SwitchingFunction(Switching::kSat, 0.1, -0.5), -1.0);
  EXPECT_DOUBLE_EQ(SwitchingFunction(Switching::kTanh, 0.1, 0.05), std::tanh(0.5));
}

TEST(ControllerTest, ParseNames) {
  Switching s;
  EXPECT_TRUE(ParseSwitching("tanh", &s));
  EXPECT_EQ(s, Switching::kTanh);
  EXPECT_FALSE(ParseSwitching("sgn", &s));
  EXPECT_TRUE(IsLawName("asmc-projected"));
  EXPECT_FALSE(IsLawName("pid"));
  ControllerConfig c;
  c.type = "asmc-projected";
  EXPECT_TRUE(std::get<AsmcLaw>(c.Active()).projected);
  c.type = "pid";
  EXPECT_THROW(c.Active(), std::invalid_argument);
  EXPECT_EQ(c.Validate().Text().rfind("type: must be one of " + LawNameList(), 0), 0u) << c.Validate();
}

TEST(ControllerTest, ValidateRejectsBadConfigs) {
  ControllerConfig c;
  c.law<AsmcLaw>().k_min = {30, 20};
  EXPECT_EQ(c.Validate().Text().rfind("k_min[0]: must not exceed k_max[0]", 0), 0u) << c.Validate();
  c = ControllerConfig{};
  c.lambda[1] = 0;
  EXPECT_EQ(c.Validate().Text().rfind("lambda[1]:", 0), 0u);
  c = ControllerConfig{};
  c.switching = Switching::kSat;
  c.width = 0;
  EXPECT_EQ(c.Validate().Text().rfind("width:", 0), 0u);
  c = ControllerConfig{};
  c.law<AsmcLaw>().epsilon[0] = std::nan("");
  EXPECT_EQ(c.Validate().Text().rfind("epsilon[0]:", 0), 0u);
  EXPECT_TRUE(ControllerConfig{}.Validate().empty());
  PlatformParams bad;
  bad.d = 0;
  EXPECT_THROW(MakeController(ControllerConfig{}, bad), std::invalid_argument);
}

/// With the exact plant as its model and no friction, the feedback
/// linearisation is exact: the commanded torque produces y_ddot = u0 + us.
TEST(ControllerTest, ExactModelLinearisesTheOutput) {
  PlatformParams p = PaperUpperPlatform();
  p.F_v = {0, 0};
  p.F_s = {0, 0};
  p.a = 0.06;  // exercise C0 too
  ControllerConfig cfg;
  cfg.switching = Switching::kTanh;
  cfg.width = 0.1;
  const auto ctrl = MakeController(cfg, p);
  const WheelModel<double> m = MakeWheelModel(p);
  ControllerState st;
  ctrl->Reset(st);
  const double x[kStateSize] = {0.1, 0.2, 0.8, 0, 0, 2.0, 1.0};
  const ReferencePoint ref{{0.3, 0.4}, {0.2, 0.1}, {-0.05, 0.02}};
  ControlOutput out;
  ctrl->Step(x, ref, 1e-3, st, out);
  // y_ddot = J_dot omega + J omega_dot must equal -Lambda e_dot + y_d_ddot - k tanh(s/w).
  const double cp = std::cos(x[kPhi]), sp = std::sin(x[kPhi]);
  const OutputJacobian J = MakeOutputJacobian(p.r, p.c(), p.d, cp, sp);
  double jdw[2], wd[2];
  OutputJacobianRate(p.r, p.c(), p.d, cp, sp, x + kOmega1, jdw);
  WheelAcceleration(m, x + kOmega1, out.tau, wd);
  const double yddot[2] = {jdw[0] + J.j11 * wd[0] + J.j12 * wd[1], jdw[1] + J.j21 * wd[0] + J.j22 * wd[1]};
  for (int i = 0; i < 2; ++i) {
    const double edot = out.s[i] - cfg.lambda[i] * out.e[i];
    const double expect = -cfg.lambda[i] * edot + ref.a[i] - out.k[i] * std::tanh(out.s[i] / cfg.width);
    EXPECT_NEAR(yddot[i], expect, 1e-10);
  }
}

/// Exact nominal parameters, no friction, smooth switching: s reaches the
/// boundary layer quickly, then e decays at the rate Lambda sets.
TEST(ControllerTest, SlidingThenErrorDecaysAtLambdaRate) {
  PlatformParams p = PaperUpperPlatform();
  p.F_v = {0, 0};
  p.F_s = {0, 0};
  ControllerConfig cfg;
  cfg.lambda = {0.8, 1.6};
  cfg.switching = Switching::kTanh;
  cfg.width = 0.05;
  cfg.law<AsmcLaw>().gamma = {0, 0};  // hold the gains: this test is about the surface
  const auto ctrl = MakeController(cfg, p);
  PeriodicShape shape;
  shape.amplitude = 1.0;
  shape.period = 1e9;  // a reference that does not move: y_d = (1, 0)
  const CircleTrajectory traj(shape);
  SimOptions opt;
  opt.duration = 8.0;
  InitialState init;  // Pc(0) = (0.5, 0): e(0) = (-0.5, 0)
  init.y = 0.3;       // e2(0) = 0.3
  std::vector<LogRow> log;
  const RunResult res = Simulate(MakeWheelModel(p), *ctrl, traj, opt, MetricsOptions{}, init, &log);
  ASSERT_FALSE(res.metrics.diverged);
  // Reaching: |s| is inside the tanh layer within 0.1 s.
  EXPECT_LT(res.metrics.reaching, 0.1);
  for (const LogRow& r : log) {
    if (r[0] < 0.5) continue;
    EXPECT_LT(std::abs(r[14]), 1e-3) << "t=" << r[0];
    EXPECT_LT(std::abs(r[15]), 1e-3) << "t=" << r[0];
  }
  // Decay rate of each channel between t = 1 s and t = 4 s.
  const std::size_t i1 = 1000, i2 = 4000;
  for (int ch = 0; ch < 2; ++ch) {
    const double rate = -std::log(std::abs(log[i2][12 + ch] / log[i1][12 + ch])) / (log[i2][0] - log[i1][0]);
    EXPECT_NEAR(rate, cfg.lambda[ch], 0.02 * cfg.lambda[ch]) << "channel " << ch;
  }
}

TEST(ControllerTest, PlestanLawGrowsOutsideAndShrinksInsideEpsilon) {
  const PlatformParams p = PaperNominalPlatform();
  ControllerConfig cfg;  // gamma (3, 4), epsilon 0.02, k_init (15, 20)
  const auto ctrl = MakeController(cfg, p);
  ControllerState st;
  ctrl->Reset(st);
  EXPECT_EQ(Mu(st)[0], 15.0);
  ControlOutput out;
  // At rest at the origin, reference ahead: |s| > epsilon on channel 1.
  const double x[kStateSize] = {0, 0, 0, 0, 0, 0, 0};
  const ReferencePoint far{{0.5 + 0.1, 0.0}, {0, 0}, {0, 0}};  // e1 = -0.1, s1 = -0.1
  ctrl->Step(x, far, 0.01, st, out);
  EXPECT_NEAR(out.s[0], -0.1, 1e-12);
  EXPECT_NEAR(Mu(st)[0], 15.0 + 0.01 * 3.0 * 0.1, 1e-12);
  const ReferencePoint near{{0.5 + 0.001, 0.0}, {0, 0}, {0, 0}};  // |s1| = 0.001 < epsilon
  const double before = Mu(st)[0];
  ctrl->Step(x, near, 0.01, st, out);
  EXPECT_NEAR(Mu(st)[0], before - 0.01 * 3.0 * 0.001, 1e-12);
}

TEST(ControllerTest, UnboundedMuVersusProjectedMu) {
  const PlatformParams p = PaperNominalPlatform();
  ControllerConfig cfg;
  cfg.law<AsmcLaw>().gamma = {1000, 1000};
  const double x[kStateSize] = {0, 0, 0, 0, 0, 0, 0};
  const ReferencePoint far{{1.5, 1.0}, {0, 0}, {0, 0}};
  ControlOutput out;
  for (const std::string type : {"asmc", "asmc-projected"}) {
    cfg.type = type;
    const auto ctrl = MakeController(cfg, p);
    ControllerState st;
    ctrl->Reset(st);
    for (int n = 0; n < 200; ++n) ctrl->Step(x, far, 1e-3, st, out);
    // The gain used is clamped either way; mu only in the projected law.
    EXPECT_LE(out.k[0], cfg.law<AsmcLaw>().k_max[0]);
    EXPECT_EQ(out.k[1], cfg.law<AsmcLaw>().k_max[1]);
    if (type == "asmc")
      EXPECT_GT(Mu(st)[1], cfg.law<AsmcLaw>().k_max[1] + 10.0);
    else
      EXPECT_EQ(Mu(st)[1], cfg.law<AsmcLaw>().k_max[1]);
  }
}

TEST(ControllerTest, FixedGainSmcKeepsItsGain) {
  const PlatformParams p = PaperNominalPlatform();
  ControllerConfig cfg;
  cfg.type = "smc";
  cfg.law<SmcLaw>().k = {12, 18};
  const auto ctrl = MakeController(cfg, p);
  EXPECT_FALSE(ctrl->AdaptsGains());
  ControllerState st;
  ctrl->Reset(st);
  ControlOutput out;
  const double x[kStateSize] = {0, 0, 0, 0, 0, 0, 0};
  const ReferencePoint far{{1.5, 1.0}, {0, 0}, {0, 0}};
  for (int n = 0; n < 100; ++n) {
    ctrl->Step(x, far, 1e-3, st, out);
    EXPECT_EQ(out.k[0], 12.0);
    EXPECT_EQ(out.k[1], 18.0);
  }
}

TEST(ControllerTest, FrictionCompensationAddsNominalFriction) {
  PlatformParams p = PaperNominalPlatform();
  p.F_v = {0.5, 0.7};
  p.F_s = {1.0, 1.2};
  ControllerConfig cfg;
  const double x[kStateSize] = {0, 0, 0.2, 0, 0, 2.0, -1.0};
  const ReferencePoint ref{{0.6, 0.1}, {0.1, 0}, {0, 0}};
  ControllerState st;
  ControlOutput plain, comp;
  const auto a = MakeController(cfg, p);
  a->Reset(st);
  a->Step(x, ref, 1e-3, st, plain);
  cfg.friction_compensation = true;
  const auto b = MakeController(cfg, p);
  b->Reset(st);
  b->Step(x, ref, 1e-3, st, comp);
  EXPECT_NEAR(comp.tau[0] - plain.tau[0], 0.5 * 2.0 + 1.0, 1e-12);
  EXPECT_NEAR(comp.tau[1] - plain.tau[1], 0.7 * -1.0 - 1.2, 1e-12);
}

}  // namespace
}  // namespace asmc

namespace asmc {
namespace {

TEST(LanesTest, SinCosTanhAndExpAgreeWithTheLibrary) {
  double worst_sin = 0, worst_cos = 0, worst_tanh = 0;
  for (double x = -40.0; x <= 40.0; x += 0.0137) {
    double s, c;
    SinCos(x, &s, &c);
    worst_sin = std::max(worst_sin, std::abs(s - std::sin(x)));
    worst_cos = std::max(worst_cos, std::abs(c - std::cos(x)));
    worst_tanh =
        std::max(worst_tanh, std::abs(Tanh(x) - std::tanh(x)) / std::max(1e-300, std::abs(std::tanh(x))));
  }
  EXPECT_LT(worst_sin, 4e-16);
  EXPECT_LT(worst_cos, 4e-16);
  EXPECT_LT(worst_tanh, 4e-16);
  for (double x : {1e-12, -3e-9, 1e-5, 0.3, -0.49, 0.51})
    EXPECT_NEAR(Tanh(x) / std::tanh(x), 1.0, 4e-16) << x;
  EXPECT_EQ(Tanh(1e3), 1.0);
  EXPECT_EQ(Tanh(-1e3), -1.0);
  EXPECT_EQ(Tanh(0.0), 0.0);
  for (double y : {0.0, 0.5, 1.0, 7.3, 39.0}) EXPECT_NEAR(ExpPositive(y) / std::exp(y), 1.0, 4e-16) << y;
  EXPECT_EQ(Pow2(-3.0), 0.125);
  // Lanes compute exactly what scalars compute, lane by lane.
  Lanes<8> x;
  for (int l = 0; l < 8; ++l) x.Set(l, -7.0 + 1.9 * l);
  Lanes<8> s, c;
  SinCos(x, &s, &c);
  const Lanes<8> t = Tanh(x * 0.3), p2 = Pow2(RoundNearest(x));
  for (int l = 0; l < 8; ++l) {
    double sl, cl;
    SinCos(x[l], &sl, &cl);
    EXPECT_EQ(s[l], sl);
    EXPECT_EQ(c[l], cl);
    EXPECT_EQ(t[l], Tanh(x[l] * 0.3));
    EXPECT_EQ(p2[l], Pow2(RoundNearest(x[l])));
  }
}

// The scalar SinCos reads its quadrant from the bits of the rounded
// argument, the lanes' in floating point: the two must agree bit for bit in
// every quadrant, on both sides of each multiple of pi/4 where the quadrant
// changes, for negative arguments and up to |x| = 1e6.
TEST(LanesTest, ScalarSinCosGivesTheLanesBitsInEveryQuadrant) {
  std::vector<double> xs;
  for (int j = -4000; j <= 4000; ++j) {
    const double edge = j * 0.78539816339744830962;  // j pi/4
    for (double dx : {-1e-12, 0.0, 1e-12, 1e-3}) xs.push_back(edge + dx);
  }
  for (double x : {1e6, -1e6, 123456.789, -98765.4321, 0.0, -0.0, 1e-300}) xs.push_back(x);
  int quadrants_seen = 0;
  while (xs.size() % 8 != 0) xs.push_back(2.5);
  for (std::size_t i = 0; i < xs.size(); i += 8) {
    Lanes<8> x, s, c;
    for (int l = 0; l < 8; ++l) x.Set(l, xs[i + l]);
    SinCos(x, &s, &c);
    for (int l = 0; l < 8; ++l) {
      double sl, cl;
      SinCos(xs[i + l], &sl, &cl);
      ASSERT_EQ(ToBits(sl), ToBits(s[l])) << xs[i + l];
      ASSERT_EQ(ToBits(cl), ToBits(c[l])) << xs[i + l];
      EXPECT_NEAR(sl, std::sin(xs[i + l]), 1e-15 * std::max(1.0, std::abs(xs[i + l]))) << xs[i + l];
      EXPECT_NEAR(cl, std::cos(xs[i + l]), 1e-15 * std::max(1.0, std::abs(xs[i + l]))) << xs[i + l];
      quadrants_seen |= 1 << ((sl < 0) * 2 + (cl < 0));
    }
  }
  EXPECT_EQ(quadrants_seen, 15);  // every sign pair of (sin, cos) occurred
}

}  // namespace
}  // namespace asmc
