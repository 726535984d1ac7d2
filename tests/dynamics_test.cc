#include "core/dynamics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/simulator.h"

namespace asmc {
namespace {

PlatformParams Frictionless(double a) {
  PlatformParams p = PaperUpperPlatform();
  p.F_v = {0, 0};
  p.F_s = {0, 0};
  p.a = a;
  return p;
}

class EnergyTest : public ::testing::TestWithParam<double> {};

// With no torque and no friction the kinetic energy omega^T H omega / 2 is
// conserved, also when C(omega) != 0 (a != 0), because C does no work.
TEST_P(EnergyTest, KineticEnergyConservedWithoutTorqueAndFriction) {
  const WheelModel<double> m = MakeWheelModel(Frictionless(GetParam()));
  double x[kStateSize] = {0.3, -0.2, 0.4, 0, 0, 4.0, -1.5};
  const double tau[2] = {0, 0};
  const double w0[2] = {x[kOmega1], x[kOmega2]};
  const double e0 = KineticEnergy(m, w0);
  double max_rel = 0;
  for (int n = 0; n < 20000; ++n) {
    Rk4Step(m, x, tau, 1e-3);
    const double w[2] = {x[kOmega1], x[kOmega2]};
    max_rel = std::max(max_rel, std::abs(KineticEnergy(m, w) - e0) / e0);
  }
  EXPECT_LT(max_rel, 1e-9);
  if (GetParam() != 0.0) {
    // The Coriolis term really acts: wheel speeds changed while energy did not.
    EXPECT_GT(std::abs(x[kOmega1] - w0[0]) + std::abs(x[kOmega2] - w0[1]), 1e-3);
  }
}

INSTANTIATE_TEST_SUITE_P(CentreOfMassOffsets, EnergyTest, ::testing::Values(0.0, 0.08, -0.2));

TEST(DynamicsTest, CoriolisTermDoesNoWork) {
  const WheelModel<double> m = MakeWheelModel(Frictionless(0.1));
  for (double w1 : {-3.0, 0.5, 2.0}) {
    for (double w2 : {-1.0, 0.0, 4.0}) {
      const double w[2] = {w1, w2};
      double c[2];
      CoriolisTorque(m, w, c);
      EXPECT_NEAR(w[0] * c[0] + w[1] * c[1], 0.0, 1e-12);
    }
  }
}

TEST(DynamicsTest, FrictionDissipatesEnergy) {
  PlatformParams p = PaperUpperPlatform();
  p.a = 0.05;
  const WheelModel<double> m = MakeWheelModel(p);
  double x[kStateSize] = {0, 0, 0, 0, 0, 3.0, 2.0};
  const double tau[2] = {0, 0};
  double prev = KineticEnergy(m, x + kOmega1);
  for (int n = 0; n < 500; ++n) {
    Rk4Step(m, x, tau, 1e-3);
    const double e = KineticEnergy(m, x + kOmega1);
    EXPECT_LT(e, prev);
    prev = e;
  }
}

TEST(DynamicsTest, HeadingFollowsHolonomicConstraint) {
  // phi = phi0 + c (theta1 - theta2) (paper eq. 4).
  const PlatformParams p = PaperUpperPlatform();
  const WheelModel<double> m = MakeWheelModel(p);
  double x[kStateSize] = {0, 0, 0.7, 0, 0, 1.0, -0.4};
  const double tau[2] = {12.0, -7.0};
  for (int n = 0; n < 3000; ++n) Rk4Step(m, x, tau, 1e-3);
  EXPECT_NEAR(x[kPhi], 0.7 + p.c() * (x[kTheta1] - x[kTheta2]), 1e-10);
}

TEST(DynamicsTest, DecouplingDeterminantIsMinusRcd) {
  const PlatformParams p = PaperNominalPlatform();
  for (double phi = -3.0; phi < 3.2; phi += 0.37) {
    const OutputJacobian J = MakeOutputJacobian(p.r, p.c(), p.d, std::cos(phi), std::sin(phi));
    EXPECT_NEAR(J.Det(), -p.r * p.c() * p.d, 1e-14);
  }
}

TEST(DynamicsTest, OutputJacobianMatchesFiniteDifferenceOfPosition) {
  // y_dot = J omega, with y = (x + d cos phi, y + d sin phi).
  const PlatformParams p = PaperUpperPlatform();
  const WheelModel<double> m = MakeWheelModel(p);
  const double x[kStateSize] = {0.2, 0.1, 0.9, 0, 0, 2.0, 0.5};
  const double tau[2] = {0, 0};
  const double h = 1e-6;
  double xp[kStateSize], xm[kStateSize];
  std::copy(x, x + kStateSize, xp);
  std::copy(x, x + kStateSize, xm);
  Rk4Step(m, xp, tau, h);
  Rk4Step(m, xm, tau, -h);
  auto out = [&](const double* s, int i) {
    return i == 0 ? s[kX] + p.d * std::cos(s[kPhi]) : s[kY] + p.d * std::sin(s[kPhi]);
  };
  const OutputJacobian J = MakeOutputJacobian(p.r, p.c(), p.d, std::cos(x[kPhi]), std::sin(x[kPhi]));
  EXPECT_NEAR((out(xp, 0) - out(xm, 0)) / (2 * h), J.j11 * x[kOmega1] + J.j12 * x[kOmega2], 1e-8);
  EXPECT_NEAR((out(xp, 1) - out(xm, 1)) / (2 * h), J.j21 * x[kOmega1] + J.j22 * x[kOmega2], 1e-8);
}

TEST(DynamicsTest, JacobianRateMatchesFiniteDifferenceAlongMotion) {
  // d/dt [J(phi(t)) omega(t)] = J_dot omega + J omega_dot, along a real
  // trajectory with torque and friction; also the kinematic part alone.
  const PlatformParams p = PaperUpperPlatform();
  const WheelModel<double> m = MakeWheelModel(p);
  const double c = p.c();
  const double x0[kStateSize] = {0.0, 0.0, 0.3, 0, 0, 3.0, 1.2};
  const double tau[2] = {20.0, -15.0};
  auto jw = [&](const double* s, double out[2]) {
    const OutputJacobian J = MakeOutputJacobian(p.r, c, p.d, std::cos(s[kPhi]), std::sin(s[kPhi]));
    out[0] = J.j11 * s[kOmega1] + J.j12 * s[kOmega2];
    out[1] = J.j21 * s[kOmega1] + J.j22 * s[kOmega2];
  };
  const double h = 1e-5;
  double xp[kStateSize], xm[kStateSize];
  std::copy(x0, x0 + kStateSize, xp);
  std::copy(x0, x0 + kStateSize, xm);
  Rk4Step(m, xp, tau, h);
  Rk4Step(m, xm, tau, -h);
  double jp[2], jm[2];
  jw(xp, jp);
  jw(xm, jm);
  double jdw[2];
  const double w[2] = {x0[kOmega1], x0[kOmega2]};
  OutputJacobianRate(p.r, c, p.d, std::cos(x0[kPhi]), std::sin(x0[kPhi]), w, jdw);
  double wdot[2];
  WheelAcceleration(m, w, tau, wdot);
  const OutputJacobian J = MakeOutputJacobian(p.r, c, p.d, std::cos(x0[kPhi]), std::sin(x0[kPhi]));
  const double expect0 = jdw[0] + J.j11 * wdot[0] + J.j12 * wdot[1];
  const double expect1 = jdw[1] + J.j21 * wdot[0] + J.j22 * wdot[1];
  EXPECT_NEAR((jp[0] - jm[0]) / (2 * h), expect0, 1e-6 * (1 + std::abs(expect0)));
  EXPECT_NEAR((jp[1] - jm[1]) / (2 * h), expect1, 1e-6 * (1 + std::abs(expect1)));

  // Kinematic part: omega frozen, phi(t) = phi0 + Omega t.
  const double yaw = c * (w[0] - w[1]);
  const double hk = 1e-6;
  double sp[kStateSize], sm[kStateSize];
  std::copy(x0, x0 + kStateSize, sp);
  std::copy(x0, x0 + kStateSize, sm);
  sp[kPhi] += yaw * hk;
  sm[kPhi] -= yaw * hk;
  jw(sp, jp);
  jw(sm, jm);
  EXPECT_NEAR((jp[0] - jm[0]) / (2 * hk), jdw[0], 1e-7);
  EXPECT_NEAR((jp[1] - jm[1]) / (2 * hk), jdw[1], 1e-7);
}

TEST(DynamicsTest, WheelAccelerationSolvesTheWheelEquation) {
  // H omega_dot + C + tau_f = tau.
  PlatformParams p = PaperUpperPlatform();
  p.a = 0.07;
  p.tau_offset = {0.3, -0.2};
  const WheelModel<double> m = MakeWheelModel(p);
  const double w[2] = {2.5, -0.7};
  const double tau[2] = {10.0, 4.0};
  double wd[2], cor[2];
  WheelAcceleration(m, w, tau, wd);
  CoriolisTorque(m, w, cor);
  for (int i = 0; i < 2; ++i) {
    const double lhs = (i == 0 ? m.h11 * wd[0] + m.h12 * wd[1] : m.h12 * wd[0] + m.h11 * wd[1]) + cor[i] +
                       p.F_v[i] * w[i] + p.F_s[i] * (w[i] > 0 ? 1 : -1) + p.tau_offset[i];
    EXPECT_NEAR(lhs, tau[i], 1e-12);
  }
}

TEST(DynamicsTest, SmoothCoulombApproachesSign) {
  PlatformParams p = PaperUpperPlatform();
  const WheelModel<double> exact = MakeWheelModel(p);
  p.SetCoulombWidth(1e-3);
  EXPECT_EQ(p.friction, "tanh");
  const WheelModel<double> smooth = MakeWheelModel(p);
  EXPECT_NEAR(FrictionTorque(smooth, 0, 0.5), FrictionTorque(exact, 0, 0.5), 1e-12);
  EXPECT_NEAR(FrictionTorque(smooth, 0, 0.0), 0.0, 1e-15);
  EXPECT_EQ(FrictionTorque(exact, 0, 0.0), 0.0);
}

// Lanes share one friction model and its constants; per-wheel values may
// differ. Two exact Coulomb models (no data at all) always agree.
TEST(DynamicsTest, FrictionShapeComparesTheModelAndItsConstantsOnly) {
  for (int k = 0; k < 4; ++k)
    EXPECT_TRUE(SameFrictionShape(Friction<double>{ExactCoulomb<double>{}},
                                  Friction<double>{ExactCoulomb<double>{}}));
  EXPECT_FALSE(
      SameFrictionShape(Friction<double>{ExactCoulomb<double>{}}, Friction<double>{SmoothCoulomb<double>{}}));
  EXPECT_TRUE(SameFrictionShape(Friction<double>{SmoothCoulomb<double>{0.02}},
                                Friction<double>{SmoothCoulomb<double>{0.02}}));
  EXPECT_FALSE(SameFrictionShape(Friction<double>{SmoothCoulomb<double>{0.02}},
                                 Friction<double>{SmoothCoulomb<double>{0.03}}));
  StribeckFriction<double> a, b;
  b.static_level = {2.0, 0.5};
  EXPECT_TRUE(SameFrictionShape(Friction<double>{a}, Friction<double>{b}));
  b.speed = 0.2;
  EXPECT_FALSE(SameFrictionShape(Friction<double>{a}, Friction<double>{b}));
}

// The turning resistance is equal and opposite on the two wheels, follows
// the sign of the speed difference, and only dissipates.
TEST(DynamicsTest, TurningResistanceIsEqualAndOppositeAndDissipative) {
  PlatformParams p = PaperUpperPlatform();
  const WheelModel<double> plain = MakeWheelModel(p);
  p.F_turn = 2.0;
  const WheelModel<double> turning = MakeWheelModel(p);
  ASSERT_TRUE(turning.has_turn);
  for (const auto& w : {std::array<double, 2>{1.0, 0.2}, std::array<double, 2>{-0.5, 0.7}}) {
    const double tau[2] = {3.0, -1.0};
    double a0[2], a1[2];
    WheelAcceleration(plain, w.data(), tau, a0);
    WheelAcceleration(turning, w.data(), tau, a1);
    // H (a1 - a0) is the extra torque.
    const double d0 = turning.h11 * (a1[0] - a0[0]) + turning.h12 * (a1[1] - a0[1]);
    const double d1 = turning.h12 * (a1[0] - a0[0]) + turning.h11 * (a1[1] - a0[1]);
    EXPECT_NEAR(d0, -d1, 1e-12);
    EXPECT_NEAR(std::abs(d0), 2.0, 1e-12);  // exact Coulomb: the full level
    EXPECT_LE(d0 * w[0] + d1 * w[1], 0.0);   // power taken out of the wheels
  }
}

// The RK4 stages rotate the heading's sine and cosine by the stage's turn
// d: a series below 0.05 rad, else a sine and cosine of phi + d. The lanes
// skip the sine and cosine where every lane turns by less; each lane must
// give the scalar's bits whether all, some or none of the lanes do, and
// both paths must give sin and cos of phi + d.
TEST(DynamicsTest, RotatedHeadingOfLanesIsTheScalarsWhateverTheTurns) {
  const double phi0 = 0.83;
  const double turns[3][8] = {{1e-3, -2e-3, 4e-2, -4.9e-2, 0.0, 1e-9, 3e-2, -1e-4},  // all small
                              {1e-3, 0.2, -4.9e-2, -0.05, 0.05, 1e-9, 0.7, -1e-4},   // mixed
                              {0.2, -0.3, 0.05, -0.05, 1.5, -2.0, 0.06, -0.06}};     // all large
  for (int row = 0; row < 3; ++row) {
    Lanes<8> phi, d, c, s;
    for (int l = 0; l < 8; ++l) phi.Set(l, phi0 + 0.4 * l), d.Set(l, turns[row][l]);
    Lanes<8> c0, s0;
    SinCos(phi, &s0, &c0);
    RotateHeading(c0, s0, phi, d, &c, &s);
    for (int l = 0; l < 8; ++l) {
      double cl, sl, sp, cp;
      SinCos(phi[l], &sp, &cp);
      RotateHeading(cp, sp, phi[l], turns[row][l], &cl, &sl);
      EXPECT_EQ(ToBits(c[l]), ToBits(cl)) << row << " " << l;
      EXPECT_EQ(ToBits(s[l]), ToBits(sl)) << row << " " << l;
      EXPECT_NEAR(cl, std::cos(phi[l] + turns[row][l]), 8e-16) << row << " " << l;
      EXPECT_NEAR(sl, std::sin(phi[l] + turns[row][l]), 8e-16) << row << " " << l;
    }
  }
}

}  // namespace
}  // namespace asmc
