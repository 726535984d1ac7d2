#include "core/platform.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/plant_registry.h"

namespace asmc {
Friction<double> PlatformParams::FrictionModel() const {
  Friction<double> out;
  std::apply(
      [&](const auto&... m) {
        ((friction == std::remove_cvref_t<decltype(m)>::kName ? (void)(out = m) : void()), ...);
      },
      friction_models);
  return out;
}

void PlatformParams::SetCoulombWidth(double width) {
  std::get<SmoothCoulomb<double>>(friction_models).width = width;
  friction = width > 0.0 ? SmoothCoulomb<double>::kName : ExactCoulomb<double>::kName;
}

Problem PlatformParams::Validate() const {
  bool known = false;
  ForEachFrictionModel([&](const auto* tag) {
    known = known || friction == std::remove_pointer_t<decltype(tag)>::kName;
  });
  if (!known) return {"friction", "must be one of " + FrictionNameList() + " (got '" + friction + "')"};
  for (const PlantParameter& p : PlantParameters()) {
    if (!p.model.empty() && p.model != friction) continue;  // another model's parameter
    if (p.derived || (p.base_inertia && !has_base_inertia)) continue;
    // Masses and inertias do not enter H once it is given as base inertia.
    for (int w = 0; w < (p.per_wheel ? 2 : 1); ++w) {
      const double v = p.get(*this, w);
      std::string msg = p.Check(v);
      if (p.key == "d" && msg.empty() && v == 0.0)
        msg = "must be a finite non-zero number (at d = 0 the decoupling matrix J is singular)";
      if (p.key == "d" && !msg.empty() && msg.rfind("must be a finite non-zero", 0) != 0)
        msg = "must be a finite non-zero number in [-10, 10] (at d = 0 the decoupling matrix J is singular; got " +
              std::to_string(v) + ")";
      if (msg.empty()) continue;
      return {p.per_wheel ? p.key + "[" + std::to_string(w) + "]" : p.key, msg};
    }
  }
  if (contact.solimp_min > contact.solimp_max)
    return {"contact.solimp_min", "must be at most contact.solimp_max (got " + std::to_string(contact.solimp_min) + " > " +
                                      std::to_string(contact.solimp_max) + ")"};
  if (has_base_inertia && !(std::abs(base_h12) < base_h11)) {
    std::ostringstream os;
    os << "must satisfy |h12| < h11 (H positive definite) (got " << base_h12 << ")";
    return {"h12", os.str()};
  }
  return {};
}

double StaticWheelLoad(const PlatformParams& p, int) {
  const double on_wheels = std::max(0.0, 1.0 - std::abs(p.a) / p.contact.caster_distance);
  return kGravity * (p.m_w + 0.5 * p.m_c * on_wheels);
}

double StaticTractionShare(const PlatformParams& p, const double torque_peak_wheel[2]) {
  double share = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double capacity = p.r * p.contact.tyre_friction[static_cast<std::size_t>(i)] * StaticWheelLoad(p, i);
    const double t = torque_peak_wheel[i];
    share = std::max(share, capacity > 0.0 ? t / capacity : (t > 0.0 ? std::numeric_limits<double>::infinity() : 0.0));
  }
  return share;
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
  int wheel = 0;
  const PlantParameter* entry = FindPlantParameter(name, &wheel);
  if (!entry || (entry->per_wheel && name == entry->key)) return false;  // a pair needs its wheel
  entry->set(p, wheel, value);
  return true;
}

}  // namespace asmc
