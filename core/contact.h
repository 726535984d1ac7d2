#pragma once
/// The plant engine a scenario runs on and what the contact engine needs
/// (docs/contact.md): the reduced Euler-Lagrange model (the default, the
/// tuner's own), or a MuJoCo model of the platform with tyres that slip,
/// casters, terrain and a chassis that leaves flat ground. The MuJoCo
/// engine lives in contact/ and registers itself (core/plant_engine.h);
/// this header is plain data.

#include <array>
#include <string>
#include <vector>

#include "core/named.h"
#include "core/problem.h"

namespace asmc {

enum class PlantEngine { kReduced, kMujoco };
inline constexpr std::array<Named<PlantEngine>, 2> kPlantEngineNames = {
    {{"reduced", PlantEngine::kReduced}, {"mujoco", PlantEngine::kMujoco}}};
const char* ToString(PlantEngine e);

/// The contact of a platform's tyres and casters with the ground, per
/// member (drawn like the plant's parameters: keys plant.contact.*, box
/// ranges ensemble.contact.*). The reduced engine uses only the tyre
/// friction and the caster distance, for the traction a wheel can carry.
struct ContactParams {
  std::array<double, 2> tyre_friction{1.0, 1.0};  ///< sliding friction coefficient of each tyre [-]
  double rolling_friction = 0.0;                 ///< MuJoCo's rolling friction of the tyres [m]
  double caster_friction = 0.0;                  ///< sliding friction of the casters (0: frictionless) [-]
  double solref_time = 0.02;                     ///< contact stiffness: MuJoCo's solref time constant [s]
  double solref_damping = 1.0;                   ///< solref damping ratio [-]
  double solimp_min = 0.9, solimp_max = 0.95;    ///< solimp impedance at zero and full width [-]
  double solimp_width = 0.001;                   ///< solimp transition width [m]
  double caster_distance = 0.3;                  ///< the casters ahead of and behind P0 [m]
  double caster_clearance = 0.001;               ///< the casters' height above flat ground at rest [m]
};

/// A region of the ground with its own tyre friction (an ice patch).
struct FrictionPatch {
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;  ///< [m]
  double friction = 0.05;                                     ///< the tyres' coefficient there [-]
};

/// The ground (keys terrain.*): a slope, friction patches and bumps; flat
/// and uniform by default. Only the MuJoCo engine has ground.
struct TerrainOptions {
  double slope = 0.0;          ///< inclination [deg], 0..45
  double slope_heading = 0.0;  ///< the uphill direction, from the x axis [deg]
  std::vector<FrictionPatch> patches;
  double bump_height = 0.0;   ///< bumps (cables, sills) across the x axis [m]; 0: none
  double bump_spacing = 1.0;  ///< distance between bumps along x [m]
  double bump_from = -5.0, bump_to = 5.0;  ///< the x range the bumps cover [m]

  bool Flat() const { return slope == 0.0 && patches.empty() && bump_height == 0.0; }
  /// The tyre friction at (x, y): the first patch there, else `ground`.
  double FrictionAt(double x, double y, double ground) const;
  Problem Validate() const;
};

/// How the MuJoCo engine runs (keys plant.engine, plant.mjcf,
/// plant.mujoco.*): generated from the plant's parameters, or a user's own
/// MJCF file with named wheel joints and chassis body.
struct ContactModel {
  PlantEngine engine = PlantEngine::kReduced;
  std::string mjcf;  ///< a user's MJCF file; empty: the model generated from plant.*
  std::array<std::string, 2> wheel_joints{"wheel1", "wheel2"};  ///< its hinge joints, right then left
  std::string chassis = "chassis";                              ///< its chassis body (a free joint)
  /// MuJoCo's step [s]: a whole fraction of every control period; 0: the
  /// largest whole fraction of it at most 0.5 ms.
  double timestep = 0.0;
  std::string integrator = "RK4";  ///< MuJoCo's: Euler, implicit or RK4 (2.2.2 has no implicitfast)
  Problem Validate() const;
  /// MuJoCo steps in one control period `ts`; throws std::invalid_argument
  /// when the timestep does not divide it.
  int StepsPer(double ts) const;
};

}  // namespace asmc
