#include "core/contact.h"

#include <cmath>
#include <stdexcept>

#include "core/format.h"

namespace asmc {

const char* ToString(PlantEngine e) { return NameOf(kPlantEngineNames, e); }

double TerrainOptions::FrictionAt(double x, double y, double ground) const {
  for (const FrictionPatch& p : patches)
    if (x >= p.x_min && x <= p.x_max && y >= p.y_min && y <= p.y_max) return p.friction;
  return ground;
}

Problem TerrainOptions::Validate() const {
  if (!(slope >= 0.0 && slope <= 45.0)) return {"slope", "must be a number of degrees in [0, 45] (got " + FormatNumber(slope) + ")"};
  if (!std::isfinite(slope_heading)) return {"slope_heading", "must be a finite number of degrees"};
  for (std::size_t k = 0; k < patches.size(); ++k) {
    const FrictionPatch& p = patches[k];
    const std::string key = "patches[" + std::to_string(k) + "]";
    if (!(std::isfinite(p.x_min) && std::isfinite(p.x_max) && std::isfinite(p.y_min) && std::isfinite(p.y_max)) ||
        !(p.x_min < p.x_max && p.y_min < p.y_max))
      return {key, "must be [x_min, x_max, y_min, y_max, friction] with x_min < x_max and y_min < y_max"};
    if (!(p.friction >= 0.0 && p.friction <= 10.0)) return {key, "its friction must be in [0, 10] (got " + FormatNumber(p.friction) + ")"};
  }
  if (!(bump_height >= 0.0 && bump_height <= 0.2)) return {"bumps.height", "must be in [0, 0.2] m (got " + FormatNumber(bump_height) + ")"};
  if (!(bump_spacing > 0.05 && bump_spacing <= 100.0)) return {"bumps.spacing", "must be in (0.05, 100] m (got " + FormatNumber(bump_spacing) + ")"};
  if (!(std::isfinite(bump_from) && std::isfinite(bump_to) && bump_from < bump_to && bump_to - bump_from <= 1000.0))
    return {"bumps.from", "bumps.from must be below bumps.to, both finite, at most 1000 m apart"};
  if (bump_height > 0.0 && (bump_to - bump_from) / bump_spacing > 1000.0)
    return {"bumps.spacing", "more than 1000 bumps in bumps.from..bumps.to: space them wider"};
  return {};
}

Problem ContactModel::Validate() const {
  if (!(timestep == 0.0 || (timestep >= 1e-6 && timestep <= 0.01)))
    return {"mujoco.timestep", "must be 0 (the largest whole fraction of the control period at most 0.5 ms) or a step in [1e-6, 0.01] s (got " +
                                   FormatNumber(timestep) + ")"};
  if (integrator != "Euler" && integrator != "implicit" && integrator != "RK4")
    return {"mujoco.integrator", "must be one of Euler, implicit, RK4 (MuJoCo 2.2.2 has no implicitfast; got '" + integrator + "')"};
  if (!mjcf.empty()) {
    for (int i = 0; i < 2; ++i)
      if (wheel_joints[static_cast<std::size_t>(i)].empty()) return {"mjcf_wheels", "names the model's two wheel joints, right then left"};
    if (chassis.empty()) return {"mjcf_chassis", "names the model's chassis body"};
  }
  return {};
}

int ContactModel::StepsPer(double ts) const {
  if (timestep == 0.0) return std::max(1, static_cast<int>(std::ceil(ts / 5e-4 - 1e-9)));
  const double n = ts / timestep;
  const double whole = std::round(n);
  if (whole < 1.0 || std::abs(n - whole) > 1e-6 * std::max(1.0, whole))
    throw std::invalid_argument("plant.mujoco.timestep: " + FormatNumber(timestep) + " s does not divide the control period " +
                                FormatNumber(ts) + " s; give a whole fraction of it, or 0 for the largest whole fraction at most 0.5 ms");
  return static_cast<int>(whole);
}

}  // namespace asmc
