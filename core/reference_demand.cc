#include "core/reference_demand.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/dynamics.h"
#include "core/format.h"
#include "core/trajectory.h"

namespace asmc {
namespace {

double PeakAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

/// Wheel speeds that move the look-ahead point at `v` with heading phi.
void WheelSpeeds(const PlatformParams& p, double d, double phi, const double v[2], double omega[2]) {
  const OutputJacobian J = MakeOutputJacobian(p.r, p.c(), d, std::cos(phi), std::sin(phi));
  const double det = J.Det();
  omega[0] = (J.j22 * v[0] - J.j12 * v[1]) / det;
  omega[1] = (-J.j21 * v[0] + J.j11 * v[1]) / det;
}

/// The torques that give wheel accelerations `alpha` at speeds `omega`.
void Torques(const WheelModel<double>& m, const double omega[2], const double alpha[2], double tau[2]) {
  const double zero[2] = {0.0, 0.0};
  double free[2];
  WheelAcceleration(m, omega, zero, free);
  const double a0 = alpha[0] - free[0], a1 = alpha[1] - free[1];
  tau[0] = m.h11 * a0 + m.h12 * a1;
  tau[1] = m.h12 * a0 + m.h11 * a1;
}

/// Peak torque per wheel of exact tracking with time stretched by s: speeds
/// omega / s, accelerations alpha / s^2, the heading's path unchanged.
void PeakTorques(const WheelModel<double>& m, const ReferenceDemand& unit, const std::vector<double> alpha[2],
                 double s, double peak[2]) {
  peak[0] = peak[1] = 0.0;
  for (std::size_t k = 0; k < unit.t.size(); ++k) {
    const double w[2] = {unit.omega[0][k] / s, unit.omega[1][k] / s};
    const double a[2] = {alpha[0][k] / (s * s), alpha[1][k] / (s * s)};
    double tau[2];
    Torques(m, w, a, tau);
    for (int i = 0; i < 2; ++i) peak[i] = std::max(peak[i], std::abs(tau[i]));
  }
}

/// The demand with its wheel accelerations kept (for rescaling).
ReferenceDemand Demand(const Scenario& sc, const PlatformParams& p, int samples, std::vector<double> alpha[2]) {
  if (Problem problem = sc.Validate()) throw std::invalid_argument(problem.Text());
  const double d = sc.nominal.d;
  if (!(std::abs(d) > 0.0))
    throw std::invalid_argument("nominal.d: the look-ahead distance must be nonzero to track a point");
  const auto ref = MakeTrajectory(sc.trajectory);
  const WheelModel<double> m = MakeWheelModel(p);
  const double T = sc.simulation.duration;
  const int n = std::max(samples, 2);
  const int sub = 8;  // heading steps between samples (midpoint rule)
  const double h = T / (n - 1);
  ReferenceDemand out;
  double phi = sc.initial.phi;
  auto rate = [&](double t, double heading) {
    const ReferencePoint y = ref->Eval(t);
    double w[2];
    WheelSpeeds(p, d, heading, y.v, w);
    return p.c() * (w[0] - w[1]);
  };
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    const ReferencePoint y = ref->Eval(t);
    double w[2];
    WheelSpeeds(p, d, phi, y.v, w);
    // omega_dot = J^-1 (y_d_ddot - J_dot omega).
    double jdot[2];
    OutputJacobianRate(p.r, p.c(), d, std::cos(phi), std::sin(phi), w, jdot);
    const double rhs[2] = {y.a[0] - jdot[0], y.a[1] - jdot[1]};
    double a[2];
    WheelSpeeds(p, d, phi, rhs, a);
    double tau[2];
    Torques(m, w, a, tau);
    out.t.push_back(t);
    for (int i = 0; i < 2; ++i) {
      out.omega[i].push_back(w[i]);
      out.tau[i].push_back(tau[i]);
      if (alpha) alpha[i].push_back(a[i]);
    }
    if (k + 1 < n)
      for (int j = 0; j < sub; ++j) {
        const double t0 = t + j * h / sub;
        phi += h / sub * rate(t0 + 0.5 * h / sub, phi + 0.5 * h / sub * rate(t0, phi));
      }
  }
  return out;
}

}  // namespace

double ReferenceDemand::PeakSpeed(int wheel) const { return PeakAbs(omega[wheel]); }
double ReferenceDemand::PeakTorque(int wheel) const { return PeakAbs(tau[wheel]); }

ReferenceDemand DemandOf(const Scenario& scenario, const PlatformParams& p, int samples) {
  return Demand(scenario, p, samples, nullptr);
}

double TimeScaleFor(const Scenario& scenario, const PlatformParams& p, const RobotLimits& limits, double fraction) {
  if (!(fraction > 0.0 && fraction <= 1.0)) throw std::invalid_argument("fraction: must be in (0, 1]");
  if (limits.torque <= 0.0 && limits.speed <= 0.0) return 1.0;
  std::vector<double> alpha[2];
  const ReferenceDemand unit = Demand(scenario, p, 4000, alpha);
  double s = 1.0;  // the least stretch each limit allows, and no shrinking
  if (limits.speed > 0.0)
    for (int i = 0; i < 2; ++i) s = std::max(s, unit.PeakSpeed(i) / (fraction * limits.speed));
  if (limits.torque > 0.0) {
    const WheelModel<double> m = MakeWheelModel(p);
    double allowed[2];
    for (int i = 0; i < 2; ++i) {
      const double floor = p.F_s[static_cast<std::size_t>(i)] + std::abs(p.tau_offset[static_cast<std::size_t>(i)]) +
                           p.F_turn;
      if (floor >= limits.torque)
        throw std::invalid_argument("wheel " + std::to_string(i + 1) + ": its Coulomb floor (F_s + |tau_offset| + "
                                    "F_turn = " + FormatNumber("%.4g", floor) +
                                    " N m) reaches the torque limit " + FormatNumber("%.4g", limits.torque) +
                                    " N m: no reference can be followed");
      allowed[i] = floor + fraction * (limits.torque - floor);
    }
    auto fits = [&](double x) {
      double peak[2];
      PeakTorques(m, unit, alpha, x, peak);
      return peak[0] <= allowed[0] && peak[1] <= allowed[1];
    };
    // The demand falls as s grows (speeds and accelerations shrink) towards
    // the floor: bracket, then bisect on log s.
    double lo = 1.0, hi = 1.0;
    while (!fits(hi) && hi < 1e6) lo = hi, hi *= 2.0;
    if (!fits(hi)) throw std::invalid_argument("the reference cannot be slowed enough for the torque limit");
    if (fits(lo)) {
      hi = lo;
    } else {
      for (int it = 0; it < 60 && hi / lo > 1.0 + 1e-9; ++it) {
        const double mid = std::sqrt(lo * hi);
        (fits(mid) ? hi : lo) = mid;
      }
    }
    s = std::max(s, hi);
  }
  return s;
}

void ScaleTime(Scenario& scenario, double s) {
  scenario.trajectory.shape.period *= s;
  scenario.trajectory.shape.start_time *= s;
  for (double& t : scenario.trajectory.t) t *= s;
  scenario.simulation.duration *= s;
}

}  // namespace asmc
