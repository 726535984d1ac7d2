#include "core/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/scenario.h"
#include "tests/allocation_counter.h"


namespace asmc {
namespace {

Scenario PaperLike(TrajectoryType type) {
  Scenario sc;
  sc.trajectory.type = type;
  return sc;
}

TEST(SimulatorTest, OptionsValidation) {
  SimOptions o;
  EXPECT_TRUE(o.Validate().empty());
  o.control_period = 0;
  EXPECT_EQ(o.Validate().Text().rfind("control_period:", 0), 0u);
  o = SimOptions{};
  o.duration = -1;
  EXPECT_EQ(o.Validate().Text().rfind("duration:", 0), 0u);
  o = SimOptions{};
  o.substeps = 0;
  EXPECT_EQ(o.Validate().Text().rfind("substeps:", 0), 0u);
  o = SimOptions{};
  o.noise.heading = -0.1;
  EXPECT_EQ(o.Validate().Text().rfind("noise.heading:", 0), 0u);
  o = SimOptions{};
  o.duration = std::nan("");
  EXPECT_EQ(o.Validate().Text().rfind("duration:", 0), 0u);
}

TEST(SimulatorTest, LogHasOneRowPerStepWithTheDocumentedColumns) {
  const Scenario sc = PaperLike(TrajectoryType::kInfinity);
  std::vector<LogRow> log;
  Scenario shortrun = sc;
  shortrun.simulation.duration = 0.5;
  const RunResult r = RunScenario(shortrun, nullptr, 0, &log);
  ASSERT_EQ(log.size(), 500u);
  EXPECT_EQ(r.metrics.steps, 500);
  EXPECT_EQ(std::string(kLogHeader),
            "t,x,y,phi,theta1,theta2,omega1,omega2,tau1,tau2,yd1,yd2,e1,e2,s1,s2,k1,k2");
  // Row 0 is the initial state the controller read; yd is the reference at t.
  EXPECT_EQ(log[0][0], 0.0);
  EXPECT_EQ(log[0][1], 0.0);
  EXPECT_NEAR(log[0][12], 0.5, 1e-12);  // e1 = d - yd1(0)
  EXPECT_NEAR(log[1][0], 1e-3, 1e-15);
  // e = Pc - yd with Pc from the logged state.
  for (const LogRow& row : log) {
    EXPECT_NEAR(row[12], row[1] + 0.5 * std::cos(row[3]) - row[10], 1e-12);
    EXPECT_NEAR(row[13], row[2] + 0.5 * std::sin(row[3]) - row[11], 1e-12);
  }
}

TEST(SimulatorTest, StepLoopAllocatesNothing) {
  const Scenario sc = PaperLike(TrajectoryType::kInfinity);
  const auto ctrl = MakeController(sc.controller, sc.nominal);
  const auto traj = MakeTrajectory(sc.trajectory);
  const WheelModel<double> plant = MakeWheelModel(sc.plant);
  SimOptions opt = sc.simulation;
  opt.noise.position = 1e-4;
  opt.delay = true;
  opt.torque_limit = 150;

  // One controller step.
  ControllerState st;
  ctrl->Reset(st);
  ControlOutput out;
  const double x[kStateSize] = {0, 0, 0.1, 0, 0, 1, 1};
  const ReferencePoint ref = traj->Eval(1.0);
  long before = asmc_testing::Allocations();
  for (int n = 0; n < 1000; ++n) ctrl->Step(x, ref, 1e-3, st, out);
  EXPECT_EQ(asmc_testing::Allocations() - before, 0);

  // A whole run makes a fixed number of allocations whatever its length:
  // none of them is in the step loop.
  opt.duration = 1.0;
  before = asmc_testing::Allocations();
  Simulate(plant, *ctrl, *traj, opt, sc.metrics, sc.initial);
  const long short_run = asmc_testing::Allocations() - before;
  opt.duration = 10.0;
  before = asmc_testing::Allocations();
  Simulate(plant, *ctrl, *traj, opt, sc.metrics, sc.initial);
  const long long_run = asmc_testing::Allocations() - before;
  EXPECT_EQ(short_run, long_run);
  // With a log, the buffer is reserved once before the loop.
  std::vector<LogRow> log;
  before = asmc_testing::Allocations();
  Simulate(plant, *ctrl, *traj, opt, sc.metrics, sc.initial, &log);
  EXPECT_LE(asmc_testing::Allocations() - before, long_run + 1);
}

TEST(SimulatorTest, SubstepsConvergeForSmoothSwitching) {
  Scenario sc = PaperLike(TrajectoryType::kCircle);
  sc.controller.switching = Switching::kTanh;
  sc.simulation.duration = 5.0;
  sc.plant.F_s = {0, 0};  // smooth right-hand side: RK4 converges at 4th order
  double final_state[3][kStateSize];
  const int subs[3] = {1, 2, 4};
  for (int k = 0; k < 3; ++k) {
    sc.simulation.substeps = subs[k];
    const RunResult r = RunScenario(sc);
    std::copy(r.final_state, r.final_state + kStateSize, final_state[k]);
  }
  const double d12 = std::abs(final_state[0][kX] - final_state[1][kX]) +
                     std::abs(final_state[0][kOmega1] - final_state[1][kOmega1]);
  const double d24 = std::abs(final_state[1][kX] - final_state[2][kX]) +
                     std::abs(final_state[1][kOmega1] - final_state[2][kOmega1]);
  EXPECT_LT(d12, 1e-8);
  EXPECT_LT(d24, d12);
}

TEST(SimulatorTest, TorqueLimitIsApplied) {
  Scenario sc = PaperLike(TrajectoryType::kInfinity);
  sc.simulation.duration = 2.0;
  sc.simulation.torque_limit = 60.0;
  std::vector<LogRow> log;
  const RunResult r = RunScenario(sc, nullptr, 0, &log);
  EXPECT_LE(r.metrics.torque_peak, 60.0);
  bool hit = false;
  for (const LogRow& row : log) hit = hit || std::abs(row[8]) == 60.0;
  EXPECT_TRUE(hit);
}

TEST(SimulatorTest, DelayAppliesTheTorqueOneSampleLate) {
  Scenario sc = PaperLike(TrajectoryType::kInfinity);
  sc.simulation.duration = 0.2;
  sc.controller.switching = Switching::kSat;
  std::vector<LogRow> now, late;
  RunScenario(sc, nullptr, 0, &now);
  sc.simulation.delay = true;
  RunScenario(sc, nullptr, 0, &late);
  EXPECT_EQ(late[0][8], 0.0);        // nothing computed before t = 0
  EXPECT_EQ(late[1][8], now[0][8]);  // same state at t = 0, torque applied at t = Ts
  EXPECT_NE(late[5][1], now[5][1]);
}

TEST(SimulatorTest, NoiseIsSeededAndScoredOnTheTrueState) {
  Scenario sc = PaperLike(TrajectoryType::kCircle);
  sc.simulation.duration = 3.0;
  sc.controller.switching = Switching::kSat;
  sc.simulation.noise.position = 1e-3;
  const RunResult a = RunScenario(sc, nullptr, 7);
  const RunResult b = RunScenario(sc, nullptr, 7);
  const RunResult c = RunScenario(sc, nullptr, 8);
  EXPECT_EQ(a.metrics.ise, b.metrics.ise);
  EXPECT_NE(a.metrics.ise, c.metrics.ise);
  std::vector<LogRow> log;
  RunScenario(sc, nullptr, 7, &log);
  // The logged position is the noisy reading, not the true one.
  sc.simulation.noise.position = 0;
  std::vector<LogRow> clean;
  RunScenario(sc, nullptr, 7, &clean);
  EXPECT_NE(log[10][1], clean[10][1]);
}

TEST(SimulatorTest, DivergenceEndsTheRunWithoutThrowing) {
  // Gains so large the torque overflows: reported as diverged, no NaN in metrics.
  Scenario sc = PaperLike(TrajectoryType::kInfinity);
  sc.controller.law<AsmcLaw>().k_init = {1e308, 1e308};
  sc.controller.law<AsmcLaw>().k_min = {1e308, 1e308};
  sc.controller.law<AsmcLaw>().k_max = {1.7e308, 1.7e308};
  RunResult r;
  ASSERT_NO_THROW(r = RunScenario(sc));
  EXPECT_TRUE(r.metrics.diverged);
  EXPECT_FALSE(r.metrics.divergence_reason.empty());
  EXPECT_LT(r.metrics.steps, 30000);
  EXPECT_TRUE(std::isfinite(r.metrics.ise));
  EXPECT_TRUE(std::isfinite(r.metrics.tail_rms));

  // A torque limit too small to hold the platform on the reference: the
  // error grows past the bound and the run ends there.
  Scenario weak = PaperLike(TrajectoryType::kCircle);
  weak.simulation.torque_limit = 0.5;
  weak.simulation.divergence_bound = 1.2;
  const RunResult w = RunScenario(weak);
  EXPECT_TRUE(w.metrics.diverged);
  EXPECT_GE(w.metrics.tail_max, 1.2);
  EXPECT_FALSE(w.metrics.converged);
}

TEST(SimulatorTest, MetricsOfAKnownSignal) {
  // Drive the accumulator directly: constant |e| = 0.02 then 0.005.
  MetricsOptions opt;
  const double kmin[2] = {10, 20}, kmax[2] = {20, 25};
  MetricsAccumulator acc(opt, 0.1, 3.0, true, kmin, kmax);
  for (int n = 0; n < 30; ++n) {
    const double t = 0.1 * n;
    const double mag = t < 1.0 ? 0.02 : 0.005;
    const double e[2] = {mag * 0.6, mag * 0.8};
    const double s[2] = {t < 0.5 ? 1.0 : 0.01, 0.0};
    const double tau[2] = {n % 2 ? 10.0 : -10.0, 3.0};
    const double k[2] = {n < 15 ? 10.0 : 15.0, 25.0};
    acc.Add(t, e, s, tau, k);
  }
  const RunMetrics m = acc.Finish(false, "");
  EXPECT_NEAR(m.duration, 3.0, 1e-12);
  EXPECT_NEAR(m.convergence, 1.0, 1e-9);  // last step with |e| > 1 cm starts at 0.9
  EXPECT_TRUE(m.converged);
  EXPECT_NEAR(m.reaching, 0.5, 1e-9);
  EXPECT_NEAR(m.ise, 10 * 0.1 * 0.02 * 0.02 + 20 * 0.1 * 0.005 * 0.005, 1e-12);
  EXPECT_NEAR(m.iae, 10 * 0.1 * 0.02 + 20 * 0.1 * 0.005, 1e-12);
  EXPECT_NEAR(m.tail_rms, 0.005, 1e-12);
  EXPECT_NEAR(m.tail_max, 0.005, 1e-12);
  EXPECT_NEAR(m.torque_peak, 10.0, 0);
  EXPECT_NEAR(m.chattering, 29 * 20.0 / 3.0, 1e-9);
  EXPECT_NEAR(m.effort, 30 * 0.1 * (100 + 9), 1e-9);
  EXPECT_NEAR(m.torque_rms, std::sqrt((100 + 9) / 2.0), 1e-12);
  EXPECT_NEAR(m.gain_at_min[0], 0.5, 1e-12);
  EXPECT_NEAR(m.gain_at_max[1], 1.0, 1e-12);
  EXPECT_NEAR(m.gain_at_min[1], 0.0, 1e-12);
}

}  // namespace
}  // namespace asmc

namespace asmc {
namespace {

// The largest |pose the controller read - true pose| at P0 over a run with
// the pose from odometry, from its log and the true tracking error.
struct OdometryRun {
  RunMetrics metrics;
  double seen_vs_true = 0.0;  // max |e measured - e true| [m]
};

OdometryRun WithOdometry(int ticks) {
  Scenario sc = PaperScenario(TrajectoryType::kInfinity);
  sc.simulation.pose = PoseSource::kOdometry;
  sc.simulation.encoder.ticks = ticks;
  std::vector<LogRow> log;
  std::vector<ContactRow> contact;
  OdometryRun out;
  out.metrics = RunScenario(sc, nullptr, 0, &log, nullptr, nullptr, &contact).metrics;
  for (std::size_t k = 0; k < log.size(); ++k)
    out.seen_vs_true = std::max(out.seen_vs_true, std::hypot(log[k][12] - contact[k].e_true[0], log[k][13] - contact[k].e_true[1]));
  return out;
}

// The reduced engine's wheels roll without slipping, so dead reckoning from
// exact wheel angles is the truth up to its midpoint rule (second order in
// the step: well under a millimetre over the 30 s run), and from encoder
// counts up to their quantisation: a heading off by at most c tick (c = r /
// 2b) over the path's length L, L c tick (about 6 mm at 2048 ticks).
TEST(OdometryTest, OnTheReducedEngineItIsTheTruthUpToEncoderQuantisation) {
  const Scenario sc = PaperScenario(TrajectoryType::kInfinity);
  EXPECT_EQ(RunScenario(sc).metrics.odometry_drift, 0.0) << "the true pose has no drift";
  const OdometryRun exact = WithOdometry(0);
  EXPECT_LT(exact.metrics.odometry_drift, 1e-4);
  EXPECT_GT(exact.metrics.odometry_drift, 0.0) << "dead reckoning is integration, not the truth itself";
  EXPECT_LT(exact.seen_vs_true, 2e-4);
  const OdometryRun counted = WithOdometry(2048);
  const double tick = 2.0 * 3.14159265358979 / 2048, path = 12.0;  // the lemniscate's 30 s, with margin [m]
  EXPECT_LT(counted.metrics.odometry_drift, path * sc.nominal.c() * tick + sc.nominal.r * tick);
  EXPECT_GT(counted.metrics.odometry_drift, exact.metrics.odometry_drift);
  EXPECT_FALSE(counted.metrics.diverged);
}

// The traction metric on the reduced engine: the peak wheel torque over
// what the static load split lets a tyre carry.
TEST(OdometryTest, TractionOnTheReducedEngineIsThePeakTorqueOverTheStaticCapacity) {
  Scenario sc = PaperScenario(TrajectoryType::kInfinity);
  const RunMetrics m = RunScenario(sc).metrics;
  const double n = StaticWheelLoad(sc.plant, 0);
  EXPECT_NEAR(n, kGravity * (sc.plant.m_w + 0.5 * sc.plant.m_c), 1e-9) << "a = 0: the casters carry nothing";
  const double peak = std::max(m.torque_peak_wheel[0], m.torque_peak_wheel[1]);
  EXPECT_DOUBLE_EQ(std::max(m.torque_peak_wheel[0], m.torque_peak_wheel[1]), m.torque_peak);
  EXPECT_NEAR(m.traction_peak, peak / (sc.plant.r * 1.0 * n), 1e-12);
  sc.plant.contact.tyre_friction = {0.5, 0.5};
  EXPECT_NEAR(RunScenario(sc).metrics.traction_peak, 2.0 * m.traction_peak, 1e-12);
}

// This binary links core alone, as a build without MuJoCo does: a run on
// the MuJoCo engine is refused with one line that says how to get it.
TEST(PlantEngineTest, WithoutMujocoItsEngineIsRefusedWithHowToGetIt) {
  Scenario sc = PaperScenario(TrajectoryType::kInfinity);
  sc.contact.engine = PlantEngine::kMujoco;
  try {
    RunScenario(sc);
    FAIL() << "a run on an engine this build lacks";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("plant.engine: mujoco:", 0), 0u) << what;
    EXPECT_NE(what.find("install libmujoco-dev"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace asmc
