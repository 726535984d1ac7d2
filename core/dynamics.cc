#include "core/dynamics.h"

namespace asmc {

WheelModel<double> MakeWheelModel(const PlatformParams& p) {
  const WheelInertia<double> h = ReducedInertia(p);
  WheelModel<double> m = WheelModel<double>::Make(h.h11, h.h12, h.mca, p.r, p.c(), p.F_v.data(), p.F_s.data(),
                                                  p.tau_offset.data(), p.FrictionModel());
  m.no_coriolis = h.mca == 0.0;
  m.turn = p.F_turn;
  m.has_turn = p.F_turn != 0.0;
  return m;
}

}  // namespace asmc
