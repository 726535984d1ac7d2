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
  if (auto msg = Check(std::isfinite(coulomb_width) && coulomb_width >= 0.0, "coulomb_width",
                       "must be a finite number >= 0 (0 = sign)", coulomb_width);
      !msg.empty())
    return msg;
  if (has_base_inertia) {
    if (auto msg =
            Check(std::isfinite(base_h11) && base_h11 > 0.0, "h11", "must be a finite number > 0", base_h11);
        !msg.empty())
      return msg;
    if (auto msg = Check(std::isfinite(base_h12) && std::abs(base_h12) < base_h11, "h12",
                         "must satisfy |h12| < h11 (H positive definite)", base_h12);
        !msg.empty())
      return msg;
    if (auto msg = Check(std::isfinite(base_mca), "mca", "must be a finite number", base_mca); !msg.empty())
      return msg;
  }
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
  if (p.has_base_inertia) return {p.base_h11, p.base_h12, p.base_mca};
  const double c = p.c();
  const double trans = p.TotalMass() * p.r * p.r / 4.0;
  const double rot = p.YawInertia() * c * c;
  return {trans + rot + p.I_yy, trans - rot, p.m_c * p.a};
}

bool SetNamedParameter(PlatformParams& p, const std::string& name, double value) {
  if (name == "h11" || name == "h12" || name == "mca" || name == "H_sum" || name == "H_diff") {
    if (!p.has_base_inertia) {
      const WheelInertia<double> h = ReducedInertia(p);
      p.base_h11 = h.h11;
      p.base_h12 = h.h12;
      p.base_mca = h.mca;
      p.has_base_inertia = true;
    }
    if (name == "H_sum" || name == "H_diff") {
      const double sum = name == "H_sum" ? value : p.base_h11 + p.base_h12;
      const double diff = name == "H_diff" ? value : p.base_h11 - p.base_h12;
      p.base_h11 = 0.5 * (sum + diff);
      p.base_h12 = 0.5 * (sum - diff);
    } else {
      (name == "h11" ? p.base_h11 : name == "h12" ? p.base_h12 : p.base_mca) = value;
    }
    return true;
  }
  struct Named {
    const char* name;
    double* target;
  };
  const Named named[] = {{"m_c", &p.m_c},
                         {"I_zzc", &p.I_zzc},
                         {"I_yy", &p.I_yy},
                         {"m_w", &p.m_w},
                         {"I_zzw", &p.I_zzw},
                         {"a", &p.a},
                         {"F_v1", &p.F_v[0]},
                         {"F_v2", &p.F_v[1]},
                         {"F_s1", &p.F_s[0]},
                         {"F_s2", &p.F_s[1]},
                         {"tau_offset1", &p.tau_offset[0]},
                         {"tau_offset2", &p.tau_offset[1]}};
  for (const Named& n : named) {
    if (name == n.name) {
      *n.target = value;
      return true;
    }
  }
  return false;
}

}  // namespace asmc
