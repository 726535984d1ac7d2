#include "identification/parameters.h"

namespace asmc::ident {

int ParamIndex(const std::string& name) {
  for (int i = 0; i < kParamCount; ++i)
    if (name == kParamNames[i]) return i;
  return -1;
}

bool UsedBy(Parametrisation mode, int p) {
  if (p <= kMca) return mode == Parametrisation::kBase;
  if (p <= kA) return mode == Parametrisation::kPhysical;
  return true;
}

std::array<double, kParamCount> ThetaOf(const PlatformParams& p) {
  const WheelInertia<double> h = ReducedInertia(p);
  return {h.h11 + h.h12,  h.h11 - h.h12, h.mca,    p.m_c,    p.I_zzc,  p.I_yy,   p.m_w,
          p.I_zzw,        p.a,           p.F_v[0], p.F_v[1], p.F_s[0], p.F_s[1], p.tau_offset[0],
          p.tau_offset[1]};
}

}  // namespace asmc::ident
