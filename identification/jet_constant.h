#pragma once
/// Constants in Jet arithmetic are plain scalars (core/friction.h,
/// ConstantOf): every translation unit that differentiates the wheel model
/// includes this before it instantiates WheelModel<Jet>.

#include <ceres/jet.h>

#include "core/friction.h"

namespace asmc {

template <typename S, int N>
struct ConstantOf<ceres::Jet<S, N>> {
  using type = S;
};

}  // namespace asmc
