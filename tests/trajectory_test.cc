#include "core/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

namespace asmc {
namespace {

/// Central differences of p and v against the analytic v and a.
void ExpectDerivativesConsistent(const Trajectory& traj, double t0, double t1, double tol) {
  const double h = 1e-5;
  for (double t = t0; t <= t1; t += (t1 - t0) / 97.0) {
    const ReferencePoint r = traj.Eval(t);
    const ReferencePoint rp = traj.Eval(t + h);
    const ReferencePoint rm = traj.Eval(t - h);
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR((rp.p[i] - rm.p[i]) / (2 * h), r.v[i], tol) << traj.Describe() << " t=" << t;
      EXPECT_NEAR((rp.v[i] - rm.v[i]) / (2 * h), r.a[i], tol) << traj.Describe() << " t=" << t;
    }
  }
}

PeriodicShape Shape(double start = 0.0) {
  PeriodicShape s;
  s.amplitude = 1.5;
  s.period = 30.0;
  s.center[0] = 0.4;
  s.center[1] = -0.2;
  s.start_time = start;
  return s;
}

TEST(TrajectoryTest, InfinityIsGeronoLemniscate) {
  const InfinityTrajectory traj(Shape());
  const double w = 2 * std::numbers::pi / 30.0;
  for (double t : {0.0, 3.3, 7.5, 21.0}) {
    const ReferencePoint r = traj.Eval(t);
    EXPECT_NEAR(r.p[0], 0.4 + 1.5 * std::sin(w * t), 1e-14);
    EXPECT_NEAR(r.p[1], -0.2 + 0.75 * std::sin(2 * w * t), 1e-14);
  }
  ExpectDerivativesConsistent(traj, 0.01, 60.0, 1e-8);
}

TEST(TrajectoryTest, CircleHasConstantRadiusAndSpeed) {
  const CircleTrajectory traj(Shape());
  for (double t = 0; t < 30; t += 1.7) {
    const ReferencePoint r = traj.Eval(t);
    EXPECT_NEAR(std::hypot(r.p[0] - 0.4, r.p[1] + 0.2), 1.5, 1e-12);
    EXPECT_NEAR(std::hypot(r.v[0], r.v[1]), 1.5 * 2 * std::numbers::pi / 30.0, 1e-12);
  }
  ExpectDerivativesConsistent(traj, 0.01, 60.0, 1e-8);
}

TEST(TrajectoryTest, StartTimeHoldsTheStartPoint) {
  const CircleTrajectory traj(Shape(2.0));
  const ReferencePoint before = traj.Eval(1.0);
  const ReferencePoint at = traj.Eval(2.0);
  EXPECT_DOUBLE_EQ(before.p[0], at.p[0]);
  EXPECT_EQ(before.v[1], 0.0);
  EXPECT_EQ(before.a[0], 0.0);
  ExpectDerivativesConsistent(traj, 2.01, 20.0, 1e-8);
}

TEST(TrajectoryTest, ShapeValidation) {
  PeriodicShape s;
  s.period = 0;
  EXPECT_EQ(s.Validate().Text().rfind("period:", 0), 0u);
  s = PeriodicShape{};
  s.amplitude = -1;
  EXPECT_EQ(s.Validate().Text().rfind("amplitude:", 0), 0u);
  EXPECT_TRUE(PeriodicShape{}.Validate().empty());
}

SplineTrajectory MakeSpline() {
  return SplineTrajectory({0, 2, 3.5, 6, 9}, {0, 1, 1.5, 0.5, 0}, {0, 0.5, -0.5, 1, 0});
}

TEST(TrajectoryTest, SplineInterpolatesWaypointsAndStartsAndEndsAtRest) {
  const SplineTrajectory s = MakeSpline();
  const double t[] = {0, 2, 3.5, 6, 9};
  const double x[] = {0, 1, 1.5, 0.5, 0};
  const double y[] = {0, 0.5, -0.5, 1, 0};
  for (int k = 0; k < 5; ++k) {
    // Evaluate just inside the range at the ends.
    const double tk = k == 0 ? 1e-12 : (k == 4 ? 9 - 1e-12 : t[k]);
    const ReferencePoint r = s.Eval(tk);
    EXPECT_NEAR(r.p[0], x[k], 1e-9);
    EXPECT_NEAR(r.p[1], y[k], 1e-9);
  }
  EXPECT_NEAR(s.Eval(1e-9).v[0], 0.0, 1e-7);
  EXPECT_NEAR(s.Eval(9 - 1e-9).v[1], 0.0, 1e-7);
  EXPECT_EQ(s.Eval(20).p[0], 0.0);
  EXPECT_EQ(s.Eval(-1).v[0], 0.0);
}

TEST(TrajectoryTest, SplineDerivativesMatchFiniteDifferences) {
  const SplineTrajectory s = MakeSpline();
  // Stay away from knots for the central difference of a piecewise cubic.
  for (double t : {0.7, 1.3, 2.6, 3.1, 4.4, 5.2, 7.0, 8.3}) {
    const double h = 1e-6;
    const ReferencePoint r = s.Eval(t), rp = s.Eval(t + h), rm = s.Eval(t - h);
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR((rp.p[i] - rm.p[i]) / (2 * h), r.v[i], 1e-7);
      EXPECT_NEAR((rp.v[i] - rm.v[i]) / (2 * h), r.a[i], 1e-7);
    }
  }
}

TEST(TrajectoryTest, SplineIsC2AtInteriorKnots) {
  const SplineTrajectory s = MakeSpline();
  for (double tk : {2.0, 3.5, 6.0}) {
    const ReferencePoint l = s.Eval(tk - 1e-9), r = s.Eval(tk + 1e-9);
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(l.v[i], r.v[i], 1e-7);
      EXPECT_NEAR(l.a[i], r.a[i], 1e-6);
    }
  }
}

TEST(TrajectoryTest, SplineRejectsBadWaypoints) {
  EXPECT_THROW(SplineTrajectory({0}, {0}, {0}), std::invalid_argument);
  EXPECT_THROW(SplineTrajectory({0, 1, 1}, {0, 1, 2}, {0, 1, 2}), std::invalid_argument);
  EXPECT_THROW(SplineTrajectory({0, 1}, {0, std::nan("")}, {0, 1}), std::invalid_argument);
  EXPECT_THROW(SplineTrajectory({0, 1}, {0, 1, 2}, {0, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace asmc
