#include "core/platform.h"

#include <cmath>
#include <sstream>

namespace asmc {
namespace {

std::string Check(bool ok, const char* key, const char* allowed, double value) {
  if (ok) return {};
  std::ostringstream os;
  os << key << ": " << allowed << " (got " << value << ")";
  return os.str();
}

}  // namespace

std::string PlatformParams::Validate() const {
  struct Positive {
    const char* key;
    double value;
  };
  const Positive positive[] = {{"r", r}, {"b", b}, {"m_c", m_c}, {"I_zzc", I_zzc}, {"I_yy", I_yy}};
  for (const auto& p : positive) {
    if (auto msg =
            Check(std::isfinite(p.value) && p.value > 0.0, p.key, "must be a finite number > 0", p.value);
        !msg.empty())
      return msg;
  }
  const Positive non_negative[] = {{"m_w", m_w}, {"I_zzw", I_zzw}};
  for (const auto& p : non_negative) {
    if (auto msg =
            Check(std::isfinite(p.value) && p.value >= 0.0, p.key, "must be a finite number >= 0", p.value);
        !msg.empty())
      return msg;
  }
  if (auto msg = Check(std::isfinite(d) && d != 0.0, "d",
                       "must be a finite non-zero number (at d = 0 the decoupling matrix J is singular)", d);
      !msg.empty())
    return msg;
  if (auto msg = Check(std::isfinite(a), "a", "must be a finite number", a); !msg.empty()) return msg;
  for (int i = 0; i < 2; ++i) {
    if (auto msg = Check(std::isfinite(F_v[i]) && F_v[i] >= 0.0, i == 0 ? "F_v[0]" : "F_v[1]",
                         "must be a finite number >= 0", F_v[i]);
        !msg.empty())
      return msg;
    if (auto msg = Check(std::isfinite(F_s[i]) && F_s[i] >= 0.0, i == 0 ? "F_s[0]" : "F_s[1]",
                         "must be a finite number >= 0", F_s[i]);
        !msg.empty())
      return msg;
    if (auto msg = Check(std::isfinite(tau_offset[i]), i == 0 ? "tau_offset[0]" : "tau_offset[1]",
                         "must be a finite number", tau_offset[i]);
        !msg.empty())
      return msg;
  }
  return {};
}

PlatformParams PaperNominalPlatform() { return PlatformParams{}; }

PlatformParams PaperUpperPlatform() {
  PlatformParams p;
  p.m_c = 188.0;
  p.I_zzc = 13.218;
  p.I_yy = 0.278;
  p.F_v = {0.5, 0.5};
  p.F_s = {1.0, 1.0};
  return p;
}

WheelInertia<double> ReducedInertia(const PlatformParams& p) {
  const double c = p.c();
  const double trans = p.TotalMass() * p.r * p.r / 4.0;
  const double rot = p.YawInertia() * c * c;
  return {trans + rot + p.I_yy, trans - rot, p.m_c * p.a};
}

}  // namespace asmc
