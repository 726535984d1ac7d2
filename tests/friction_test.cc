// The friction models as a battery, like the laws': every model of the
// registry (core/friction.h FrictionModels) against a curve written here
// independently, at known points; its power against the wheels' motion,
// through the plant's own acceleration; and its derivatives (what
// identification's automatic differentiation takes) against central
// differences. A model added to the registry without a reference curve
// here fails the first test by name. Then super-twisting's own equations.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/dynamics.h"
#include "core/friction.h"
#include "core/law_super_twisting.h"
#include "core/platform.h"

namespace asmc {

/// Forward-mode dual number: the value and one derivative.
struct Dual {
  double v = 0.0, d = 0.0;
  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: constants convert, as a Jet's do
  Dual(double value, double deriv) : v(value), d(deriv) {}
};
inline Dual operator+(const Dual& a, const Dual& b) { return {a.v + b.v, a.d + b.d}; }
inline Dual operator-(const Dual& a, const Dual& b) { return {a.v - b.v, a.d - b.d}; }
inline Dual operator-(const Dual& a) { return {-a.v, -a.d}; }
inline Dual operator*(const Dual& a, const Dual& b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
inline Dual operator/(const Dual& a, const Dual& b) { return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)}; }
inline bool operator>(const Dual& a, const Dual& b) { return a.v > b.v; }
inline bool operator<(const Dual& a, const Dual& b) { return a.v < b.v; }
inline Dual exp(const Dual& a) { return {std::exp(a.v), std::exp(a.v) * a.d}; }
inline Dual tanh(const Dual& a) {
  const double t = std::tanh(a.v);
  return {t, (1.0 - t * t) * a.d};
}

namespace {

/// Every friction model's name, from the registry.
std::vector<std::string> ModelNames() {
  std::vector<std::string> out;
  ForEachFrictionModel([&out](const auto* tag) { out.emplace_back(std::remove_pointer_t<decltype(tag)>::kName); });
  return out;
}

/// The model's parameters set to values other than its defaults, inside
/// their declared ranges: the shared ones (width, speed) to `shared`, the
/// per-wheel ones to `wheel[i]`.
template <typename M>
M WithValues(double shared, const std::array<double, 2>& wheel) {
  M m;
  for (const auto& p : M::Parameters()) {
    if (p.scalar) m.*p.scalar = shared;
    if (p.per_wheel) m.*p.per_wheel = wheel;
  }
  return m;
}

/// The Coulomb-type level of each model, written from its definition in
/// docs/model.md: fs the Coulomb level, w the shared constant, st the
/// per-wheel static level.
using Curve = std::function<double(double fs, double w, double st, double omega)>;
const std::map<std::string, Curve>& ReferenceCurves() {
  static const std::map<std::string, Curve> curves = {
      {"coulomb", [](double fs, double, double, double om) { return om > 0 ? fs : (om < 0 ? -fs : 0.0); }},
      {"tanh", [](double fs, double w, double, double om) { return fs * std::tanh(om / w); }},
      {"stribeck",
       [](double fs, double ws, double st, double om) {
         const double sign = om > 0 ? 1.0 : (om < 0 ? -1.0 : 0.0);
         return (fs + (st - fs) * std::exp(-(om / ws) * (om / ws))) * sign;
       }},
  };
  return curves;
}

TEST(FrictionBatteryTest, EveryModelFollowsItsCurveAtKnownPoints) {
  for (const std::string& name : ModelNames())
    EXPECT_TRUE(ReferenceCurves().count(name)) << "friction model '" << name
                                               << "' has no reference curve in tests/friction_test.cc";
  const double shared = 0.2;
  const std::array<double, 2> st = {2.5, 0.4};  // above and below the Coulomb level
  const double fs = 1.3;
  ForEachFrictionModel([&](const auto* tag) {
    using M = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    const auto curve = ReferenceCurves().find(M::kName);
    if (curve == ReferenceCurves().end()) return;
    const M m = WithValues<M>(shared, st);
    for (int i = 0; i < 2; ++i)
      for (double om : {-4.0, -0.3, -0.05, -1e-6, 0.0, 1e-6, 0.05, 0.2, 0.3, 4.0}) {
        const double want = curve->second(fs, shared, st[static_cast<std::size_t>(i)], om);
        EXPECT_NEAR(m.Level(i, fs, om), want, 1e-14 * (1.0 + std::abs(want))) << M::kName << " wheel " << i
                                                                              << " omega " << om;
      }
  });
  // Known values: tanh at one width is tanh(1) of the level; Stribeck at
  // rest-side speeds starts at its static level and ends at Coulomb's.
  EXPECT_NEAR(WithValues<SmoothCoulomb<double>>(0.2, {}).Level(0, 1.3, 0.2), 1.3 * 0.76159415595576489, 1e-15);
  const auto s = WithValues<StribeckFriction<double>>(0.2, st);
  EXPECT_NEAR(s.Level(0, fs, 1e-9), 2.5, 1e-12);
  EXPECT_NEAR(s.Level(0, fs, 2.0), fs, 1e-12);  // exp(-100)
  EXPECT_NEAR(s.Level(1, fs, -1e-9), -0.4, 1e-12);
}

// Friction only takes energy out: with no torque applied, the power
// omega^T H omega_dot of the plant's own wheel acceleration is never
// positive, for every model, at random speeds, levels and inertias (a
// turning resistance included).
TEST(FrictionBatteryTest, EveryModelDissipatesThroughThePlantAcceleration) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> speed(-6.0, 6.0), level(0.0, 3.0), unit(0.0, 1.0);
  ForEachFrictionModel([&](const auto* tag) {
    using M = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    for (int trial = 0; trial < 400; ++trial) {
      PlatformParams p;
      p.m_c = 50.0 + 150.0 * unit(rng);
      p.I_zzc = 3.0 + 10.0 * unit(rng);
      p.friction = M::kName;
      p.F_v = {level(rng), level(rng)};
      p.F_s = {level(rng), level(rng)};
      p.F_turn = trial % 2 ? level(rng) : 0.0;
      std::get<M>(p.friction_models) = WithValues<M>(0.01 + unit(rng), {level(rng), level(rng)});
      const WheelModel<double> wm = MakeWheelModel(p);
      const double omega[2] = {speed(rng), trial % 5 == 0 ? 0.0 : speed(rng)};
      const double tau[2] = {0.0, 0.0};
      double acc[2];
      WheelAcceleration(wm, omega, tau, acc);
      const double power = omega[0] * (wm.h11 * acc[0] + wm.h12 * acc[1]) + omega[1] * (wm.h12 * acc[0] + wm.h11 * acc[1]);
      EXPECT_LE(power, 1e-8) << M::kName << " at omega " << omega[0] << ", " << omega[1];
      // And each wheel's friction torque opposes its own motion.
      for (int i = 0; i < 2; ++i) EXPECT_GE(FrictionTorque(wm, i, omega[i]) * omega[i], 0.0) << M::kName;
    }
  });
}

// The derivatives automatic differentiation takes: d level / d omega, d
// level / d F_s and d level / d (each per-wheel parameter), on a dual number
// through the model's own template, against central differences of the
// double model, away from omega = 0 where the exact laws jump.
TEST(FrictionBatteryTest, EveryModelsJacobianMatchesFiniteDifferences) {
  const std::array<double, 2> st = {2.1, 0.6};
  ForEachFrictionModel([&](const auto* tag) {
    using M = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    const M m = WithValues<M>(0.3, st);
    const auto md = m.template As<Dual>();
    for (int i = 0; i < 2; ++i)
      for (double om : {-2.0, -0.4, -0.1, 0.07, 0.25, 1.5}) {
        const double fs = 1.1, h = 1e-6;
        auto central = [&](const std::function<double(double)>& f, double x) {
          return (f(x + h) - f(x - h)) / (2.0 * h);
        };
        const double d_om = md.Level(i, Dual(fs), Dual(om, 1.0)).d;
        EXPECT_NEAR(d_om, central([&](double x) { return m.Level(i, fs, x); }, om), 1e-6 * (1.0 + std::abs(d_om)))
            << M::kName << " d/domega at " << om;
        const double d_fs = md.Level(i, Dual(fs, 1.0), Dual(om)).d;
        EXPECT_NEAR(d_fs, central([&](double x) { return m.Level(i, x, om); }, fs), 1e-7) << M::kName << " d/dF_s";
        // Each per-wheel parameter of wheel i, seeded in turn (Zip pairs them).
        int k = 0, n = 0;
        M::Zip(m, m, [&n](const double&, const double&) { ++n; });
        for (k = 0; k < n; ++k) {
          auto seeded = md;
          int at = 0;
          M::Zip(seeded, m, [&](Dual& a, const double&) { a.d = (at++ == k) ? 1.0 : 0.0; });
          const double d_p = seeded.Level(i, Dual(fs), Dual(om)).d;
          auto moved = [&](double delta) {
            M copy = m;
            int j = 0;
            M::Zip(copy, m, [&](double& a, const double&) {
              if (j++ == k) a += delta;
            });
            return copy.Level(i, fs, om);
          };
          EXPECT_NEAR(d_p, (moved(h) - moved(-h)) / (2.0 * h), 1e-7) << M::kName << " parameter " << k;
        }
      }
  });
}

// Super-twisting, its equations (docs/model.md): us = v - alpha |s|^(1/2)
// sw(s), and v advances by one Euler step, v <- v - Ts beta sw(s), from 0;
// checked against those lines over a sequence of sliding values.
TEST(SuperTwistingTest, TermAndIntegralFollowTheirEquations) {
  SuperTwistingLaw law;
  law.alpha = {3.0, 7.5};
  law.beta = {9.0, 20.0};
  SuperTwistingLaw::State<double> st;
  law.Reset(st);
  const double ts = 2e-3;
  double v[2] = {0.0, 0.0};
  for (double s1 : {0.4, 0.1, -0.02, 0.0, -0.3, 0.25, 1e-4}) {
    const double s[2] = {s1, -0.5 * s1};
    const double sw[2] = {std::tanh(s[0] / 0.05), std::tanh(s[1] / 0.05)};
    double k[2], us[2];
    law.Gain(st, k);
    law.Term(st, k, s, sw, us);
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(k[i], law.alpha[static_cast<std::size_t>(i)]);
      EXPECT_NEAR(us[i], v[i] - law.alpha[static_cast<std::size_t>(i)] * std::sqrt(std::abs(s[i])) * sw[i], 1e-15);
    }
    law.Advance(st, s, sw, ts);
    for (int i = 0; i < 2; ++i) {
      v[i] -= ts * law.beta[static_cast<std::size_t>(i)] * sw[i];
      EXPECT_NEAR(st.v[i], v[i], 1e-15);
    }
  }
}

// What the equations give: on the double integrator s_dot = us + d(t) with a
// disturbance of bounded rate (|d_dot| <= C = 10 m/s^3) and the default
// gains (alpha = 1.5 sqrt(C), beta = 1.1 C), s and s_dot reach zero in
// finite time and stay within the sampled-data band O(Ts^2) and O(Ts); the
// integral v takes up the disturbance (v -> -d). Sign switching.
TEST(SuperTwistingTest, RejectsABoundedRateDisturbanceInFiniteTime) {
  const SuperTwistingLaw law;  // alpha 4.7, beta 11
  SuperTwistingLaw::State<double> st;
  law.Reset(st);
  const double ts = 1e-4;
  double s = 0.5, worst_s = 0.0, worst_rate = 0.0, worst_v = 0.0;
  for (int n = 0; n < 100000; ++n) {  // 10 s
    const double t = n * ts;
    const double d = 2.0 * std::sin(5.0 * t);  // |d_dot| = 10 at most
    const double sv[2] = {s, 0.0};
    const double sw[2] = {s > 0 ? 1.0 : (s < 0 ? -1.0 : 0.0), 0.0};
    double k[2], us[2];
    law.Gain(st, k);
    law.Term(st, k, sv, sw, us);
    const double rate = us[0] + d;
    if (t > 3.0) {
      worst_s = std::max(worst_s, std::abs(s));
      worst_rate = std::max(worst_rate, std::abs(rate));
      worst_v = std::max(worst_v, std::abs(st.v[0] + d));
    }
    law.Advance(st, sv, sw, ts);
    s += ts * rate;
  }
  EXPECT_LT(worst_s, 1e-5);       // 0.5 m at the start
  EXPECT_LT(worst_rate, 0.05);    // beta Ts = 1.1e-3 per step; a few steps of chattering
  EXPECT_LT(worst_v, 0.05);       // v carries -d
}

}  // namespace
}  // namespace asmc
