#pragma once
/// One RK4 step of the two wheel speeds with the torque held over the step:
/// the integration every fit simulation, shooting segment and prediction of
/// identification uses.

#include "core/dynamics.h"

namespace asmc::ident {

/// `flatten` for the functions that evaluate the wheel model on Ceres Jets:
/// GCC otherwise leaves each Jet operation an out-of-line call, and the
/// Jacobian of output error costs about four times as much. Sanitizer
/// builds leave inlining to the compiler (ASMC_NO_FLATTEN).
#if defined(ASMC_NO_FLATTEN)
#define ASMC_JET_FLATTEN
#else
#define ASMC_JET_FLATTEN __attribute__((flatten))
#endif

template <typename T>
ASMC_JET_FLATTEN void WheelRk4(const WheelModel<T>& m, T w[2], const T tau[2], double h) {
  T k1[2], k2[2], k3[2], k4[2], tmp[2];
  WheelAcceleration(m, w, tau, k1);
  for (int i = 0; i < 2; ++i) tmp[i] = w[i] + 0.5 * h * k1[i];
  WheelAcceleration(m, tmp, tau, k2);
  for (int i = 0; i < 2; ++i) tmp[i] = w[i] + 0.5 * h * k2[i];
  WheelAcceleration(m, tmp, tau, k3);
  for (int i = 0; i < 2; ++i) tmp[i] = w[i] + h * k3[i];
  WheelAcceleration(m, tmp, tau, k4);
  for (int i = 0; i < 2; ++i) w[i] = w[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

}  // namespace asmc::ident
