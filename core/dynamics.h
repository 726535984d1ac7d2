#pragma once
/// Reduced Euler-Lagrange dynamics of the platform (docs/equations.md section 2,
/// paper eqs. 5-17 corrected) and the output map of the look-ahead point Pc
/// (docs/equations.md section 3, paper eqs. 18-22).
///
/// The wheel dynamics are written once, templated on the scalar, so the
/// simulator (double) and identification (Ceres Jets) share one definition.

#include <cmath>
#include <type_traits>

#include "core/friction.h"
#include "core/lanes.h"
#include "core/platform.h"

namespace asmc {

/// Indices of the 7-element plant state.
enum StateIndex : int { kX = 0, kY, kPhi, kTheta1, kTheta2, kOmega1, kOmega2, kStateSize };

/// Everything the wheel dynamics need, in the base parameters, with the
/// friction model (core/friction.h).
template <typename T>
struct WheelModel {
  T h11, h12;      ///< reduced inertia entries [kg m^2]
  T inv11, inv12;  ///< entries of H^-1 (same symmetric structure)
  T mca;           ///< m_c a [kg m]
  Constant<T> r, c;  ///< wheel radius [m], r/(2b) [-]
  T fv[2], fs[2], offset[2];
  Friction<T> friction;  ///< the Coulomb-type law and its own parameters
  /// Skid-steer turning resistance [N m]: a Coulomb-type torque on the
  /// wheel-speed difference, +turn on wheel 1 and -turn on wheel 2 (0: none).
  T turn{};
  /// m_c a is exactly 0 and not being differentiated: C(omega) is skipped.
  bool no_coriolis = false;
  /// Some member has a turning resistance; without one it is skipped.
  bool has_turn = false;

  static WheelModel Make(const T& h11_, const T& h12_, const T& mca_, const Constant<T>& r_, const Constant<T>& c_,
                         const T fv_[2], const T fs_[2], const T offset_[2],
                         const Friction<T>& friction_ = ExactCoulomb<T>{}) {
    WheelModel m;
    m.h11 = h11_;
    m.h12 = h12_;
    const T det = h11_ * h11_ - h12_ * h12_;
    m.inv11 = h11_ / det;
    m.inv12 = -h12_ / det;
    m.mca = mca_;
    m.r = r_;
    m.c = c_;
    for (int i = 0; i < 2; ++i) {
      m.fv[i] = fv_[i];
      m.fs[i] = fs_[i];
      m.offset[i] = offset_[i];
    }
    m.friction = friction_;
    return m;
  }
};

/// Wheel model of a parameter set, with its friction model.
WheelModel<double> MakeWheelModel(const PlatformParams& p);

/// Friction torque of one wheel, tau_f = F_v omega + level(omega) + offset
/// (paper eq. 25 with the model's Coulomb-type level, plus an optional
/// constant offset) [N m].
template <typename T, typename F>
inline T FrictionTorqueWith(const WheelModel<T>& m, const F& model, int i, const T& omega) {
  return m.fv[i] * omega + model.Level(i, m.fs[i], omega) + m.offset[i];
}
template <typename T>
inline T FrictionTorque(const WheelModel<T>& m, int i, const T& omega) {
  return VisitFriction(m.friction, [&](const auto& f) { return FrictionTorqueWith(m, f, i, omega); });
}

/// The skid-steer turning resistance at a wheel-speed difference dw [N m]:
/// turn tanh(dw / width) with the smoothed Coulomb law, turn sign(dw)
/// otherwise. It acts +on wheel 1 and -on wheel 2, so its power
/// turn(dw) dw is never negative: it only dissipates.
template <typename T, typename F>
inline T TurnResistance(const WheelModel<T>& m, const F& model, const T& dw) {
  if constexpr (std::is_same_v<F, SmoothCoulomb<T>>) {
    return m.turn * SmoothSign(dw / Constant<T>(model.width));
  } else {
    return m.turn * Sign(dw);
  }
}

/// Velocity-dependent term C(omega) of docs/equations.md section 2 [N m]; zero for a = 0
/// and power-free (omega^T C = 0).
template <typename T>
inline void CoriolisTorque(const WheelModel<T>& m, const T omega[2], T out[2]) {
  using K = Constant<T>;
  const T v = m.r * (omega[0] + omega[1]) * K(0.5);
  const T yaw = m.c * (omega[0] - omega[1]);
  const T k = m.mca * yaw;
  out[0] = k * (m.c * v - m.r * K(0.5) * yaw);
  out[1] = k * (-m.c * v - m.r * K(0.5) * yaw);
}

/// omega_dot = H^-1 (tau - C(omega) - tau_f(omega)) [rad/s^2], with the
/// friction model already picked from the variant (an integrator picks it
/// once per step, not once per stage).
template <typename T, typename F>
inline void WheelAccelerationWith(const WheelModel<T>& m, const F& model, const T omega[2], const T tau[2],
                                  T omega_dot[2]) {
  T f0 = tau[0], f1 = tau[1];
  if (!m.no_coriolis) {  // (tau - 0) - tau_f is tau - tau_f: skipping C changes no bit
    T cor[2];
    CoriolisTorque(m, omega, cor);
    f0 = f0 - cor[0];
    f1 = f1 - cor[1];
  }
  f0 = f0 - FrictionTorqueWith(m, model, 0, omega[0]);
  f1 = f1 - FrictionTorqueWith(m, model, 1, omega[1]);
  if (m.has_turn) {
    const T turn = TurnResistance(m, model, omega[0] - omega[1]);
    f0 = f0 - turn;
    f1 = f1 + turn;
  }
  omega_dot[0] = m.inv11 * f0 + m.inv12 * f1;
  omega_dot[1] = m.inv12 * f0 + m.inv11 * f1;
}
template <typename T>
inline void WheelAcceleration(const WheelModel<T>& m, const T omega[2], const T tau[2], T omega_dot[2]) {
  VisitFriction(m.friction, [&](const auto& f) { WheelAccelerationWith(m, f, omega, tau, omega_dot); });
}

/// Full 7-state right-hand side (kinematics of docs/equations.md section 2 and the
/// wheel dynamics) for torques held constant.
template <typename T>
inline void PlatformRhs(const WheelModel<T>& m, const T x[kStateSize], const T tau[2], T dx[kStateSize]) {
  using std::cos;
  using std::sin;
  const T omega[2] = {x[kOmega1], x[kOmega2]};
  const T v = m.r * (omega[0] + omega[1]) * T(0.5);
  dx[kX] = v * cos(x[kPhi]);
  dx[kY] = v * sin(x[kPhi]);
  dx[kPhi] = m.c * (omega[0] - omega[1]);
  dx[kTheta1] = omega[0];
  dx[kTheta2] = omega[1];
  WheelAcceleration(m, omega, tau, dx + kOmega1);
}

/// PlatformRhs with cos(phi) and sin(phi) given, so an integrator can
/// reuse them across stages (doubles and lanes), and the friction model
/// picked from the variant.
template <typename V, typename F>
inline void PlatformRhsWithHeading(const WheelModel<V>& m, const F& model, const V x[kStateSize], const V& cos_phi,
                                   const V& sin_phi, const V tau[2], V dx[kStateSize]) {
  const V omega[2] = {x[kOmega1], x[kOmega2]};
  const V v = m.r * (omega[0] + omega[1]) * 0.5;
  dx[kX] = v * cos_phi;
  dx[kY] = v * sin_phi;
  dx[kPhi] = m.c * (omega[0] - omega[1]);
  dx[kTheta1] = omega[0];
  dx[kTheta2] = omega[1];
  WheelAccelerationWith(m, model, omega, tau, dx + kOmega1);
}

/// cos and sin of phi + d from those of phi: angle addition with a Taylor
/// series of d (exact to round-off for |d| < 0.05 rad), else SinCos.
template <typename V>
inline void RotateHeadingSeries(const V& cos_phi, const V& sin_phi, const V& d, V* c, V* s) {
  const V d2 = d * d;
  const V cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 * (1.0 / 40320.0))));
  const V sd =
      d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0 - d2 * (1.0 / 362880.0)))));
  *c = cos_phi * cd - sin_phi * sd;
  *s = sin_phi * cd + cos_phi * sd;
}
inline void RotateHeading(double cos_phi, double sin_phi, double phi, double d, double* c, double* s) {
  if (std::abs(d) < 0.05) {
    RotateHeadingSeries(cos_phi, sin_phi, d, c, s);
    return;
  }
  SinCos(phi + d, s, c);
}
template <int N, int W>
inline void RotateHeading(const Lanes<N, W>& cos_phi, const Lanes<N, W>& sin_phi, const Lanes<N, W>& phi,
                          const Lanes<N, W>& d, Lanes<N, W>* c, Lanes<N, W>* s) {
  Lanes<N, W> cs, ss, cl, sl;
  RotateHeadingSeries(cos_phi, sin_phi, d, &cs, &ss);
  const LaneMask<N, W> small = Abs(d) < 0.05;
  // A stage turns the heading by a few mrad at a 1 ms step and a yaw rate
  // of a few rad/s, so every lane usually takes the series; the sine and
  // cosine are then skipped, which gives the same bits.
  if (AllLanes(small)) {
    *c = cs;
    *s = ss;
    return;
  }
  SinCos(phi + d, &sl, &cl);
  *c = Select(small, cs, cl);
  *s = Select(small, ss, sl);
}

/// Kinetic energy omega^T H omega / 2 [J].
template <typename T>
inline T KineticEnergy(const WheelModel<T>& m, const T omega[2]) {
  return T(0.5) * (m.h11 * (omega[0] * omega[0] + omega[1] * omega[1]) + T(2) * m.h12 * omega[0] * omega[1]);
}

/// Decoupling matrix J(phi) of y_dot = J omega (docs/equations.md section 3), row major.
struct OutputJacobian {
  double j11, j12, j21, j22;
  double Det() const { return j11 * j22 - j12 * j21; }
};

inline OutputJacobian MakeOutputJacobian(double r, double c, double d, double cos_phi, double sin_phi) {
  const double hr = 0.5 * r;
  const double cd = c * d;
  return {hr * cos_phi - cd * sin_phi, hr * cos_phi + cd * sin_phi, hr * sin_phi + cd * cos_phi,
          hr * sin_phi - cd * cos_phi};
}

/// J_dot omega (docs/equations.md section 3) [m/s^2].
inline void OutputJacobianRate(double r, double c, double d, double cos_phi, double sin_phi,
                               const double omega[2], double out[2]) {
  const double yaw = c * (omega[0] - omega[1]);
  const double sum = omega[0] + omega[1];
  const double hr = 0.5 * r;
  out[0] = -hr * sin_phi * yaw * sum - d * cos_phi * yaw * yaw;
  out[1] = hr * cos_phi * yaw * sum - d * sin_phi * yaw * yaw;
}

}  // namespace asmc
