// Every control law, trajectory and switching function through the same
// battery: the loop slides, the plant conserves energy with no input, a
// step allocates nothing, and the lock-step lanes give each member what the
// one-member loop gives it, bit for bit, having really run in the lanes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <tuple>

#include "core/laws.h"
#include "core/scenario.h"
#include "core/simulator.h"
#include "tests/allocation_counter.h"


namespace asmc {
namespace {

/// Every law name of the registry.
std::vector<std::string> AllLaws() {
  std::vector<std::string> out;
  Laws::ForEach([&out](const auto* tag) {
    for (const char* n : std::remove_pointer_t<decltype(tag)>::kNames) out.emplace_back(n);
  });
  return out;
}

using Case = std::tuple<std::string, TrajectoryType, Switching>;

Scenario Make(const Case& c, double duration) {
  const auto& [law, trajectory, switching] = c;
  Scenario sc = PaperScenario(trajectory == TrajectoryType::kWaypoints ? TrajectoryType::kInfinity : trajectory);
  sc.trajectory.type = trajectory;
  if (trajectory == TrajectoryType::kWaypoints) {
    sc.trajectory.t = {0, 2, 4, 6};
    sc.trajectory.x = {0.5, 1.0, 1.2, 0.8};
    sc.trajectory.y = {0.0, 0.3, 0.9, 1.2};
  }
  sc.controller.type = law;
  sc.controller.switching = switching;
  sc.controller.width = 0.05;
  sc.simulation.duration = duration;
  return sc;
}

class LawBatteryTest : public ::testing::TestWithParam<Case> {};

// With the plant equal to the model and no friction, s reaches the layer
// and stays there: |s| below the reaching tolerance after the transient.
TEST_P(LawBatteryTest, TheLoopSlides) {
  Scenario sc = Make(GetParam(), 6.0);
  sc.plant = sc.nominal;
  std::vector<LogRow> log;
  const RunResult r = RunScenario(sc, nullptr, 0, &log);
  ASSERT_FALSE(r.metrics.diverged) << r.metrics.divergence_reason;
  EXPECT_TRUE(r.metrics.reached);
  EXPECT_LT(r.metrics.reaching, 3.0);
  double worst = 0.0;
  for (const LogRow& row : log)
    if (row[0] > 4.0) worst = std::max({worst, std::abs(row[14]), std::abs(row[15])});
  EXPECT_LT(worst, 0.05);
}

// The plant of every case: with no torque and no friction the kinetic
// energy of the wheels is conserved (C does no work).
TEST_P(LawBatteryTest, ThePlantConservesEnergyWithNoInput) {
  Scenario sc = Make(GetParam(), 1.0);
  sc.plant.F_v = {0, 0};
  sc.plant.F_s = {0, 0};
  sc.plant.a = 0.08;
  const WheelModel<double> m = MakeWheelModel(sc.plant);
  double x[kStateSize] = {0, 0, 0.3, 0, 0, 4.0, -1.5};
  const double tau[2] = {0, 0};
  const double w0[2] = {x[kOmega1], x[kOmega2]};
  const double e0 = KineticEnergy(m, w0);
  for (int k = 0; k < 2000; ++k) Rk4Step(m, x, tau, 1e-3);
  const double w1[2] = {x[kOmega1], x[kOmega2]};
  EXPECT_NEAR(KineticEnergy(m, w1), e0, 1e-9 * e0);
}

// A controller step and a whole run allocate nothing.
TEST_P(LawBatteryTest, AStepAllocatesNothing) {
  const Scenario sc = Make(GetParam(), 0.5);
  const auto ctrl = MakeController(sc.controller, sc.nominal);
  const auto traj = MakeTrajectory(sc.trajectory);
  ControllerState st;
  ctrl->Reset(st);
  ControlOutput out;
  double x[kStateSize] = {0.1, 0.0, 0.1, 0, 0, 0.5, 0.4};
  const WheelModel<double> plant = MakeWheelModel(sc.plant);
  Simulate(plant, *ctrl, *traj, sc.simulation, sc.metrics, sc.initial);  // warm up
  const long before = asmc_testing::Allocations();
  for (int n = 0; n < 500; ++n) ctrl->Step(x, traj->Eval(n * 1e-3), 1e-3, st, out);
  Simulate(plant, *ctrl, *traj, sc.simulation, sc.metrics, sc.initial);
  EXPECT_EQ(asmc_testing::Allocations() - before, 0);
}

// The lanes give every member what the one-member loop gives it, bit for
// bit, with noise, a delay and a limit on, and they did run in the lanes.
TEST_P(LawBatteryTest, TheLanesMatchTheOneMemberLoopBitForBit) {
  Scenario sc = Make(GetParam(), 3.0);
  sc.simulation.noise.position = 1e-3;
  sc.simulation.noise.wheel_speed = 0.01;
  sc.simulation.delay = true;
  sc.simulation.torque_limit = 150.0;
  EnsembleSpec spec;
  spec.size = 11;
  spec.control_period = {1e-3, 3e-3};
  const auto members = DrawEnsemble(sc.plant, spec);
  EnsemblePath path;
  const auto lanes = EvaluateEnsemble(sc, members, 2, &path);
  const auto one = EvaluateEnsembleScalar(sc, members, 1);
  EXPECT_EQ(path.lane_members, 11);
  EXPECT_EQ(path.scalar_members, 0);
  for (std::size_t i = 0; i < members.size(); ++i) {
    EXPECT_EQ(lanes[i].ise, one[i].ise) << i;
    EXPECT_EQ(lanes[i].chattering, one[i].chattering) << i;
    EXPECT_EQ(lanes[i].effort, one[i].effort) << i;
    EXPECT_EQ(lanes[i].k_highest[1], one[i].k_highest[1]) << i;
    EXPECT_EQ(lanes[i].steps, one[i].steps) << i;
    EXPECT_EQ(lanes[i].diverged, one[i].diverged) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(
    EveryLaw, LawBatteryTest,
    ::testing::Combine(::testing::ValuesIn(AllLaws()),
                       ::testing::Values(TrajectoryType::kInfinity, TrajectoryType::kCircle,
                                         TrajectoryType::kWaypoints),
                       ::testing::ValuesIn(kSwitchings)),
    [](const ::testing::TestParamInfo<Case>& p) {
      std::string law = std::get<0>(p.param);
      for (char& c : law)
        if (c == '-') c = 'X';
      return law + "_" + ToString(std::get<1>(p.param)) + "_" + ToString(std::get<2>(p.param));
    });

// Each law runs its own term in the lanes: the same members give different
// results under different laws, and an identified plant (smooth Coulomb,
// Gaussian members) runs in the lanes too.
TEST(LawBatteryTest, TheLanesRunTheLawTheConfigNames) {
  Scenario sc = Make({"asmc", TrajectoryType::kInfinity, Switching::kSat}, 3.0);
  EnsembleSpec spec;
  spec.size = 8;
  const auto members = DrawEnsemble(sc.plant, spec);
  std::vector<double> ise;
  for (const std::string& law : AllLaws()) {
    sc.controller.type = law;
    ise.push_back(EvaluateEnsemble(sc, members, 1)[3].ise);
  }
  for (std::size_t a = 0; a < ise.size(); ++a)
    for (std::size_t b = a + 1; b < ise.size(); ++b) {
      if (AllLaws()[a] == "asmc" && AllLaws()[b] == "asmc-projected") continue;  // the same until mu leaves its bounds
      EXPECT_NE(ise[a], ise[b]) << AllLaws()[a] << " and " << AllLaws()[b];
    }

  sc.controller.type = "asmc";
  sc.plant.SetCoulombWidth(0.02);
  spec.gaussian.names = {"m_c", "F_s1"};
  spec.gaussian.mean = {150, 1.0};
  spec.gaussian.covariance = {25, 0, 0, 0.01};
  const auto identified = DrawEnsemble(sc.plant, spec);
  EnsemblePath path;
  const auto lanes = EvaluateEnsemble(sc, identified, 2, &path);
  const auto one = EvaluateEnsembleScalar(sc, identified, 1);
  EXPECT_EQ(path.lane_members, 8);
  for (std::size_t i = 0; i < identified.size(); ++i) EXPECT_EQ(lanes[i].ise, one[i].ise) << i;
  // Mixed friction shapes are grouped, never sent to the one-member loop.
  std::vector<EnsembleMember> mixed = identified;
  mixed[2].plant.friction = "coulomb";
  mixed[5].plant.friction = "stribeck";
  const auto grouped = EvaluateEnsemble(sc, mixed, 2, &path);
  const auto grouped_one = EvaluateEnsembleScalar(sc, mixed, 1);
  EXPECT_EQ(path.groups, 3);
  EXPECT_EQ(path.lane_members, 8);
  for (std::size_t i = 0; i < mixed.size(); ++i) EXPECT_EQ(grouped[i].ise, grouped_one[i].ise) << i;
}

}  // namespace
}  // namespace asmc
