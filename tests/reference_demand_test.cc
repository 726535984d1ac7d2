#include "core/reference_demand.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/dynamics.h"
#include "core/trajectory.h"

namespace asmc {
namespace {

/// The paper's infinity with a smooth Coulomb law, so that the open-loop
/// replay below integrates well where a wheel's speed crosses zero.
Scenario Smooth(double duration) {
  Scenario sc;
  sc.plant.SetCoulombWidth(0.05);
  sc.simulation.duration = duration;
  return sc;
}

// The demand is the inverse of the simulator's model: its torques, applied
// open loop from a start on the path, move the look-ahead point along y_d.
TEST(ReferenceDemandTest, ItsTorquesReplayedOpenLoopTrackTheReference) {
  const Scenario sc = Smooth(10.0);
  const int n = 20001;
  const ReferenceDemand demand = DemandOf(sc, sc.plant, n);
  const auto ref = MakeTrajectory(sc.trajectory);
  const WheelModel<double> m = MakeWheelModel(sc.plant);
  const double d = sc.nominal.d;
  const ReferencePoint y0 = ref->Eval(0.0);
  double x[kStateSize] = {};
  x[kPhi] = sc.initial.phi;
  x[kX] = y0.p[0] - d * std::cos(x[kPhi]);
  x[kY] = y0.p[1] - d * std::sin(x[kPhi]);
  x[kOmega1] = demand.omega[0][0];
  x[kOmega2] = demand.omega[1][0];
  const double h = demand.t[1] - demand.t[0];
  double worst = 0.0;
  for (int k = 0; k + 1 < n; ++k) {
    // RK4 with the torque linear over the sample.
    auto tau_at = [&](double f, double tau[2]) {
      for (int i = 0; i < 2; ++i) tau[i] = (1 - f) * demand.tau[i][k] + f * demand.tau[i][k + 1];
    };
    double k1[kStateSize], k2[kStateSize], k3[kStateSize], k4[kStateSize], s[kStateSize], tau[2];
    tau_at(0.0, tau);
    PlatformRhs(m, x, tau, k1);
    for (int j = 0; j < kStateSize; ++j) s[j] = x[j] + 0.5 * h * k1[j];
    tau_at(0.5, tau);
    PlatformRhs(m, s, tau, k2);
    for (int j = 0; j < kStateSize; ++j) s[j] = x[j] + 0.5 * h * k2[j];
    PlatformRhs(m, s, tau, k3);
    for (int j = 0; j < kStateSize; ++j) s[j] = x[j] + h * k3[j];
    tau_at(1.0, tau);
    PlatformRhs(m, s, tau, k4);
    for (int j = 0; j < kStateSize; ++j) x[j] += h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    const ReferencePoint y = ref->Eval(demand.t[k + 1]);
    worst = std::max(worst, std::hypot(x[kX] + d * std::cos(x[kPhi]) - y.p[0], x[kY] + d * std::sin(x[kPhi]) - y.p[1]));
  }
  EXPECT_LT(worst, 1e-6) << "open-loop replay of the demand leaves the reference by " << worst << " m";
  // And it asks for real work: friction and acceleration, not zero.
  EXPECT_GT(demand.PeakTorque(0), sc.plant.F_s[0]);
}

TEST(ReferenceDemandTest, TheTimeScaleMeetsTheBindingLimitExactly) {
  Scenario sc = Smooth(30.0);
  const ReferenceDemand unit = DemandOf(sc, sc.plant);
  // A speed limit that binds: the peak wheel speed becomes half of it.
  {
    Scenario s = sc;
    const RobotLimits limits{0.0, 0.4 * unit.PeakSpeed(0)};
    const double k = TimeScaleFor(s, s.plant, limits);
    EXPECT_GT(k, 1.0);
    ScaleTime(s, k);
    EXPECT_DOUBLE_EQ(s.trajectory.shape.period, 30.0 * k);
    EXPECT_DOUBLE_EQ(s.simulation.duration, 30.0 * k);
    const ReferenceDemand scaled = DemandOf(s, s.plant);
    EXPECT_NEAR(std::max(scaled.PeakSpeed(0), scaled.PeakSpeed(1)), 0.5 * limits.speed, 1e-9 * limits.speed);
  }
  // A torque limit that binds: the peak torque is the Coulomb floor plus
  // half of what the limit leaves above it.
  {
    Scenario s = sc;
    const double floor = sc.plant.F_s[0];  // both wheels alike
    const RobotLimits limits{floor + 0.4 * (unit.PeakTorque(0) - floor), 0.0};
    const double k = TimeScaleFor(s, s.plant, limits);
    EXPECT_GT(k, 1.0);
    ScaleTime(s, k);
    const ReferenceDemand scaled = DemandOf(s, s.plant);
    const double peak = std::max(scaled.PeakTorque(0), scaled.PeakTorque(1));
    EXPECT_NEAR(peak, floor + 0.5 * (limits.torque - floor), 1e-6 * limits.torque);
  }
  // Limits the reference stays well within: no slowing, and no speeding up.
  EXPECT_EQ(TimeScaleFor(sc, sc.plant, RobotLimits{10.0 * unit.PeakTorque(0), 10.0 * unit.PeakSpeed(0)}), 1.0);
  EXPECT_EQ(TimeScaleFor(sc, sc.plant, RobotLimits{}), 1.0);
}

TEST(ReferenceDemandTest, ACoulombFloorAtTheTorqueLimitIsRefusedNamingTheWheel) {
  Scenario sc = Smooth(30.0);
  sc.plant.F_s = {1.0, 6.0};
  try {
    TimeScaleFor(sc, sc.plant, RobotLimits{5.0, 0.0});
    FAIL() << "no refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("wheel 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("torque limit 5"), std::string::npos) << e.what();
  }
  sc.nominal.d = 0.0;
  EXPECT_THROW(DemandOf(sc, sc.plant), std::invalid_argument);
}

}  // namespace
}  // namespace asmc
