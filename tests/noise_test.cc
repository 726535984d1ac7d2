#include "core/noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/scenario.h"

namespace asmc {
namespace {

TEST(NoiseTest, LogMatchesTheLibraryToAnUlp) {
  for (double x : {1e-300, 2.3e-10, 0.5, 0.70710678, 0.9999999, 1.0, 1.0000001, 1.41421356, 2.0, 3.7, 1e5,
                   1e300}) {
    EXPECT_NEAR(Log(x), std::log(x), 2.3e-16 * std::abs(std::log(x)) + 1e-300) << x;
  }
  // Lanes give the same bits as scalars.
  Lanes<8> v;
  for (int l = 0; l < 8; ++l) v.Set(l, 0.1 + 0.37 * l);
  const Lanes<8> lv = Log(v);
  for (int l = 0; l < 8; ++l) EXPECT_EQ(lv[l], Log(0.1 + 0.37 * l));
}

TEST(NoiseTest, DrawsAreStandardNormalAndIndependent) {
  // Moments of 2e5 draws: mean 0, variance 1, no correlation within a pair
  // or between consecutive counters; the tails match the normal's.
  const int n = 100000;
  double s0 = 0, s1 = 0, q0 = 0, q1 = 0, c01 = 0, c_next = 0, prev = 0, k4 = 0;
  int beyond3 = 0;
  for (int k = 0; k < n; ++k) {
    double z0, z1;
    NormalPair<double>(12345u, static_cast<std::uint64_t>(k), &z0, &z1);
    s0 += z0;
    s1 += z1;
    q0 += z0 * z0;
    q1 += z1 * z1;
    c01 += z0 * z1;
    c_next += z0 * prev;
    prev = z0;
    k4 += z0 * z0 * z0 * z0;
    beyond3 += std::abs(z0) > 3.0;
  }
  const double se = 1.0 / std::sqrt(n);  // standard error of a mean of unit-variance terms
  EXPECT_NEAR(s0 / n, 0.0, 5 * se);
  EXPECT_NEAR(s1 / n, 0.0, 5 * se);
  EXPECT_NEAR(q0 / n, 1.0, 5 * std::sqrt(2.0) * se);
  EXPECT_NEAR(q1 / n, 1.0, 5 * std::sqrt(2.0) * se);
  EXPECT_NEAR(c01 / n, 0.0, 5 * se);
  EXPECT_NEAR(c_next / n, 0.0, 5 * se);
  EXPECT_NEAR(k4 / n, 3.0, 5 * std::sqrt(96.0) * se);  // fourth moment of N(0,1) is 3, variance 96
  // P(|z| > 3) = 0.0027: 270 expected, Poisson sd 16.
  EXPECT_NEAR(beyond3, 270, 5 * 16.4);
}

TEST(NoiseTest, LanesDrawWhatScalarsDraw) {
  ULanes<8> seeds, counters;
  for (int l = 0; l < 8; ++l) {
    seeds.Set(l, 1000u + 17u * l);
    counters.Set(l, 99u * l);
  }
  Lanes<8> z0, z1;
  NormalPair<Lanes<8>>(seeds, counters, &z0, &z1);
  for (int l = 0; l < 8; ++l) {
    double a, b;
    NormalPair<double>(1000u + 17u * l, 99u * l, &a, &b);
    EXPECT_EQ(z0[l], a);
    EXPECT_EQ(z1[l], b);
  }
}

TEST(NoiseTest, AChannelSwitchedOffShiftsNoOther) {
  const double x[kStateSize] = {1, 2, 0.3, 4, 5, 6, 7};
  double with[kStateSize], without[kStateSize];
  const NoiseTable all = NoiseTable::Make(1e-3, 1e-2, 1e-3, 0.1);
  const NoiseTable no_heading = NoiseTable::Make(1e-3, 0.0, 1e-3, 0.1);
  MeasureWithNoise(all, 77u, 12.0, x, with);
  MeasureWithNoise(no_heading, 77u, 12.0, x, without);
  EXPECT_NE(with[kPhi], x[kPhi]);
  EXPECT_EQ(without[kPhi], x[kPhi]);
  for (int j : {kX, kY, kTheta1, kTheta2, kOmega1, kOmega2}) EXPECT_EQ(with[j], without[j]) << j;
  // Scaled by its own sigma only.
  const NoiseTable double_speed = NoiseTable::Make(1e-3, 1e-2, 1e-3, 0.2);
  double twice[kStateSize];
  MeasureWithNoise(double_speed, 77u, 12.0, x, twice);
  EXPECT_NEAR(twice[kOmega1] - x[kOmega1], 2.0 * (with[kOmega1] - x[kOmega1]), 1e-15);
  EXPECT_EQ(twice[kX], with[kX]);
}

TEST(NoiseTest, TheLoopReadsTheStreamOfItsNoiseSeed) {
  // At step 0 the state is the known start, so the logged reading is the
  // start plus sigma times the member's draws for counter 0..2.
  Scenario sc;
  sc.simulation.duration = 0.01;
  sc.controller.switching = Switching::kSat;
  sc.simulation.noise.position = 2e-3;
  sc.simulation.noise.wheel_speed = 0.02;
  sc.initial.x = 0.25;
  std::vector<LogRow> log;
  RunScenario(sc, nullptr, 5, &log);
  double z[3][2];
  for (int p = 0; p < 3; ++p) NormalPair<double>(5u, static_cast<std::uint64_t>(p), &z[p][0], &z[p][1]);
  EXPECT_EQ(log[0][1], 0.25 + 2e-3 * z[0][0]);  // x: pair 0
  EXPECT_EQ(log[0][2], 0.0 + 2e-3 * z[0][1]);   // y
  EXPECT_EQ(log[0][3], 0.0);                    // heading noise off
  EXPECT_EQ(log[0][6], 0.0 + 0.02 * z[1][1]);   // omega1: pair 1
  EXPECT_EQ(log[0][7], 0.0 + 0.02 * z[2][0]);   // omega2: pair 2
  RunScenario(sc, nullptr, 6, &log);
  EXPECT_NE(log[0][1], 0.25 + 2e-3 * z[0][0]);  // another seed, another stream
}

}  // namespace
}  // namespace asmc
