#include "core/plant_registry.h"
#include "core/format.h"

#include <cmath>
#include <sstream>

namespace asmc {
namespace {

PlantParameter Number(const char* key, const char* unit, double lo, double hi, bool lo_open,
                      double PlatformParams::*member, bool in_box = false) {
  PlantParameter p;
  p.key = key, p.unit = unit, p.lo = lo, p.hi = hi, p.lo_open = lo_open, p.in_box = in_box;
  p.get = [member](const PlatformParams& q, int) { return q.*member; };
  p.set = [member](PlatformParams& q, int, double v) { q.*member = v; };
  return p;
}

PlantParameter Pair(const char* key, const char* unit, double lo, double hi,
                    std::array<double, 2> PlatformParams::*member, bool in_box = false) {
  PlantParameter p;
  p.key = key, p.unit = unit, p.per_wheel = true, p.lo = lo, p.hi = hi, p.in_box = in_box;
  p.get = [member](const PlatformParams& q, int w) { return (q.*member)[static_cast<std::size_t>(w)]; };
  p.set = [member](PlatformParams& q, int w, double v) { (q.*member)[static_cast<std::size_t>(w)] = v; };
  return p;
}

/// m_c, I_zzc, I_yy, m_w, I_zzw, a: the masses and inertias H comes from
/// unless its base entries are given.
PlantParameter Physical(PlantParameter p) {
  p.physical_inertia = true;
  return p;
}

/// h11, h12, mca: setting one makes H come from them (filled from the
/// masses first); read, they are H's entries whichever way it is given.
PlantParameter Base(const char* key, const char* unit, double lo, double hi, bool lo_open,
                    double PlatformParams::*member, double (*of)(const WheelInertia<double>&)) {
  PlantParameter p = Number(key, unit, lo, hi, lo_open, member);
  p.base_inertia = true;
  p.get = [of](const PlatformParams& q, int) { return of(ReducedInertia(q)); };
  p.set = [member](PlatformParams& q, int, double v) {
    if (!q.has_base_inertia) {
      const WheelInertia<double> h = ReducedInertia(q);
      q.base_h11 = h.h11, q.base_h12 = h.h12, q.base_mca = h.mca;
      q.has_base_inertia = true;
    }
    q.*member = v;
  };
  return p;
}

/// H_sum = h11 + h12 and H_diff = h11 - h12, the eigenvalues of H (forward
/// and turning inertia at the wheels), as identification estimates them:
/// setting one keeps the other.
PlantParameter Eigen(const char* key, double sign) {
  PlantParameter p;
  p.key = key, p.unit = "kg m^2", p.lo = 1e-8, p.hi = 2e6, p.lo_open = false;
  p.base_inertia = true, p.derived = true;
  p.get = [sign](const PlatformParams& q, int) {
    const WheelInertia<double> h = ReducedInertia(q);
    return h.h11 + sign * h.h12;
  };
  p.set = [sign](PlatformParams& q, int, double v) {
    const WheelInertia<double> h = ReducedInertia(q);
    const double other = h.h11 - sign * h.h12;  // the eigenvalue that stays
    const double sum = sign > 0 ? v : other, diff = sign > 0 ? other : v;
    q.base_h11 = 0.5 * (sum + diff), q.base_h12 = 0.5 * (sum - diff), q.base_mca = h.mca;
    q.has_base_inertia = true;
  };
  return p;
}

// Lower bounds of what must be positive are physical floors, not 0: a
// wheel of 1e-320 m is accepted by "> 0" and divides by zero at t = 0.
std::vector<PlantParameter> Build() {
  std::vector<PlantParameter> t = {
      Physical(Number("m_c", "kg", 1e-3, 1e6, false, &PlatformParams::m_c, true)),
      Physical(Number("I_zzc", "kg m^2", 1e-6, 1e6, false, &PlatformParams::I_zzc, true)),
      Physical(Number("I_yy", "kg m^2", 1e-8, 1e4, false, &PlatformParams::I_yy, true)),
      Pair("F_v", "N m s/rad", 0.0, 1e4, &PlatformParams::F_v, true),
      Pair("F_s", "N m", 0.0, 1e5, &PlatformParams::F_s, true),
      Pair("tau_offset", "N m", -1e5, 1e5, &PlatformParams::tau_offset, true),
      Number("F_turn", "N m", 0.0, 1e5, false, &PlatformParams::F_turn, true),
      Physical(Number("m_w", "kg", 0.0, 1e5, false, &PlatformParams::m_w, true)),
      Physical(Number("I_zzw", "kg m^2", 0.0, 1e4, false, &PlatformParams::I_zzw, true)),
      Physical(Number("a", "m", -10.0, 10.0, false, &PlatformParams::a, true)),
      Number("r", "m", 1e-3, 10.0, false, &PlatformParams::r),
      Number("b", "m", 1e-3, 10.0, false, &PlatformParams::b),
      Number("d", "m", -10.0, 10.0, false, &PlatformParams::d),
      Base("h11", "kg m^2", 1e-8, 1e6, false, &PlatformParams::base_h11,
           [](const WheelInertia<double>& h) { return h.h11; }),
      Base("h12", "kg m^2", -1e6, 1e6, false, &PlatformParams::base_h12,
           [](const WheelInertia<double>& h) { return h.h12; }),
      Base("mca", "kg m", -1e6, 1e6, false, &PlatformParams::base_mca,
           [](const WheelInertia<double>& h) { return h.mca; }),
      Eigen("H_sum", 1.0),
      Eigen("H_diff", -1.0),
  };
  // The ground contact (core/contact.h): keys plant.contact.*.
  auto contact = [&t](const char* key, const char* unit, double lo, double hi, bool lo_open, double ContactParams::*member,
                      bool in_box) {
    PlantParameter p;
    p.key = std::string("contact.") + key, p.unit = unit, p.lo = lo, p.hi = hi, p.lo_open = lo_open;
    p.in_box = in_box, p.contact = true;
    p.get = [member](const PlatformParams& q, int) { return q.contact.*member; };
    p.set = [member](PlatformParams& q, int, double v) { q.contact.*member = v; };
    t.push_back(p);
  };
  {
    PlantParameter p;
    p.key = "contact.tyre_friction", p.unit = "-", p.per_wheel = true, p.lo = 0.0, p.hi = 10.0, p.in_box = true;
    p.contact = true;
    p.get = [](const PlatformParams& q, int w) { return q.contact.tyre_friction[static_cast<std::size_t>(w)]; };
    p.set = [](PlatformParams& q, int w, double v) { q.contact.tyre_friction[static_cast<std::size_t>(w)] = v; };
    t.push_back(p);
  }
  contact("rolling_friction", "m", 0.0, 1.0, false, &ContactParams::rolling_friction, true);
  contact("caster_friction", "-", 0.0, 10.0, false, &ContactParams::caster_friction, true);
  contact("solref_time", "s", 1e-4, 1.0, false, &ContactParams::solref_time, true);
  contact("solref_damping", "-", 0.01, 100.0, false, &ContactParams::solref_damping, true);
  contact("solimp_min", "-", 0.0, 0.9999, false, &ContactParams::solimp_min, false);
  contact("solimp_max", "-", 0.0, 0.9999, false, &ContactParams::solimp_max, false);
  contact("solimp_width", "m", 0.0, 1.0, true, &ContactParams::solimp_width, false);
  contact("caster_distance", "m", 0.01, 10.0, false, &ContactParams::caster_distance, false);
  contact("caster_clearance", "m", 0.0, 0.1, false, &ContactParams::caster_clearance, true);
  // The friction models' own parameters, from their declarations.
  ForEachFrictionModel([&t](const auto* tag) {
    using M = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    for (const auto& d : M::Parameters()) {
      PlantParameter p;
      p.key = d.name, p.unit = d.unit, p.lo = d.lo, p.hi = d.hi, p.lo_open = d.lo_open, p.model = M::kName;
      p.per_wheel = d.per_wheel != nullptr;
      // Per-wheel values are lane values; a model's constants (widths,
      // speeds) are shared by the lanes, so a box does not draw them.
      p.in_box = p.per_wheel;
      const auto scalar = d.scalar;
      const auto per_wheel = d.per_wheel;
      const bool selects = d.selects;
      p.get = [scalar, per_wheel](const PlatformParams& q, int w) {
        const M& m = std::get<M>(q.friction_models);
        return scalar ? m.*scalar : (m.*per_wheel)[static_cast<std::size_t>(w)];
      };
      p.set = [scalar, per_wheel, selects](PlatformParams& q, int w, double v) {
        M& m = std::get<M>(q.friction_models);
        if (scalar)
          m.*scalar = v;
        else
          (m.*per_wheel)[static_cast<std::size_t>(w)] = v;
        if (selects) q.friction = v > 0.0 ? M::kName : ExactCoulomb<double>::kName;
      };
      t.push_back(p);
    }
  });
  return t;
}

}  // namespace

std::string PlantParameter::Check(double v) const {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  if (ok) return {};
  return "must be a finite number " + std::string(lo_open ? "> " : ">= ") + FormatNumber(lo) + ", at most " + FormatNumber(hi) +
         " (got " + FormatNumber(v) + ")";
}

const std::vector<PlantParameter>& PlantParameters() {
  static const std::vector<PlantParameter> table = Build();
  return table;
}

const PlantParameter* FindPlantParameter(const std::string& name, int* wheel) {
  for (const PlantParameter& p : PlantParameters()) {
    if (p.key == name && !p.per_wheel) {
      if (wheel) *wheel = 0;
      return &p;
    }
    if (p.per_wheel)
      for (int w = 0; w < 2; ++w)
        if (p.Name(w) == name || (p.key == name && w == 0)) {
          if (wheel) *wheel = w;
          return &p;
        }
  }
  return nullptr;
}

}  // namespace asmc
