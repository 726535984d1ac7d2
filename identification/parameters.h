#pragma once
/// The parameter vector of identification and its map to the wheel model.
///
/// One vector holds both parametrisations; the unused one is held fixed:
///  - base:     H_sum = h11 + h12, H_diff = h11 - h12 (the two inertia
///              combinations wheel signals determine: the eigenvalues of H,
///              forward and turning inertia at the wheels; H is positive
///              definite exactly when both are > 0) and m_c a
///  - physical: m_c, I_zzc, I_yy, m_w, I_zzw, a (only two inertia
///              combinations are identifiable: fix or give priors to the rest)
/// plus per-wheel viscous and Coulomb friction and torque offsets.

#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "core/dynamics.h"
#include "core/platform.h"

namespace asmc::ident {

enum Param : int {
  kHsum = 0,
  kHdiff,
  kMca,  // base
  kMc,
  kIzzc,
  kIyy,
  kMw,
  kIzzw,
  kA,  // physical
  kFv1,
  kFv2,
  kFs1,
  kFs2,
  kOff1,
  kOff2,  // friction and offsets
  kFturn,  // skid-steer turning resistance (fixed at 0 unless freed)
  kParamCount
};
inline constexpr int kThetaSize = kParamCount;

/// Names as they appear in params.json, --fix/--prior/--bound and messages:
/// each is a name of the plant-parameter registry (core/plant_registry.h),
/// which gives its unit, range and accessor.
inline constexpr const char* kParamNames[kParamCount] = {
    "H_sum", "H_diff", "mca",  "m_c",  "I_zzc", "I_yy",        "m_w",        "I_zzw",
    "a",     "F_v1",   "F_v2", "F_s1", "F_s2",  "tau_offset1", "tau_offset2", "F_turn"};
/// -1 when the name is not a parameter.
int ParamIndex(const std::string& name);
/// The registry's unit of parameter p.
const std::string& ParamUnit(int p);

enum class Parametrisation { kBase, kPhysical };

struct ParamSpec {
  double value = 0.0;  ///< start value (or the value, when fixed)
  bool fixed = false;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool has_prior = false;
  double prior_mean = 0.0, prior_sd = 0.0;
};

/// Whether parameter p takes part in the given parametrisation at all.
bool UsedBy(Parametrisation mode, int p);

/// Wheel model of a parameter vector; r and b are known geometry.
/// `with_turn`: the skid-steer term is evaluated (TurnInModel); without
/// it the model is the same as with F_turn = 0, at less cost.
/// The reduced inertia entries h11, h12 and m_c a of a parameter vector.
template <typename T>
void InertiaFromTheta(const T* theta, Parametrisation mode, double r, double b, T& h11, T& h12, T& mca) {
  if (mode == Parametrisation::kBase) {
    h11 = T(0.5) * (theta[kHsum] + theta[kHdiff]);
    h12 = T(0.5) * (theta[kHsum] - theta[kHdiff]);
    mca = theta[kMca];
  } else {
    const double c = r / (2.0 * b);
    const T m = theta[kMc] + T(2.0) * theta[kMw];
    const T I = theta[kIzzc] + theta[kMc] * theta[kA] * theta[kA] + T(2.0 * b * b) * theta[kMw] +
                T(2.0) * theta[kIzzw];
    const T trans = m * T(r * r / 4.0);
    const T rot = I * T(c * c);
    h11 = trans + rot + theta[kIyy];
    h12 = trans - rot;
    mca = theta[kMc] * theta[kA];
  }
}

template <typename T>
WheelModel<T> ModelFromTheta(const T* theta, Parametrisation mode, double r, double b, double coulomb_width,
                             bool with_turn) {
  const double c = r / (2.0 * b);
  T h11, h12, mca;
  InertiaFromTheta(theta, mode, r, b, h11, h12, mca);
  const T fv[2] = {theta[kFv1], theta[kFv2]};
  const T fs[2] = {theta[kFs1], theta[kFs2]};
  const T off[2] = {theta[kOff1], theta[kOff2]};
  WheelModel<T> m = WheelModel<T>::Make(h11, h12, mca, r, c, fv, fs, off, SmoothCoulomb<T>{coulomb_width});
  m.turn = theta[kFturn];
  m.has_turn = with_turn;
  return m;
}

/// A value vector: the skid-steer term is evaluated only where it is not 0.
inline WheelModel<double> ModelFromTheta(const double* theta, Parametrisation mode, double r, double b,
                                         double coulomb_width) {
  return ModelFromTheta(theta, mode, r, b, coulomb_width, theta[kFturn] != 0.0);
}

/// Whether a fit must carry the skid-steer term: it is free, or fixed at a
/// value other than 0.
inline bool TurnInModel(const ParamSpec& turn) { return !turn.fixed || turn.value != 0.0; }

/// The full vector of a platform, read through the registry: base entries
/// from its H (however it is given), physical ones as given.
std::array<double, kParamCount> ThetaOf(const PlatformParams& p);

}  // namespace asmc::ident
