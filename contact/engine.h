#pragma once
/// The MuJoCo plant engine (docs/contact.md): a scenario with `plant.engine:
/// mujoco` runs the same closed loop (controller, sensors, odometry, delay,
/// drive, events, metrics) against a MuJoCo model of the platform, generated
/// from its parameters or read from the user's MJCF file, with tyres that
/// slip, casters and terrain. RegisterEngines() makes RunScenario and
/// EvaluateEnsemble send such scenarios here; in a build without MuJoCo it
/// registers nothing and the scenario is refused with how to get it.

#include <memory>
#include <string>
#include <vector>

#include "core/scenario.h"

namespace asmc::contact {

/// Registers every engine this build has (MuJoCo, when found at configure
/// time). Call once at a program's start; calling it again changes nothing.
void RegisterEngines();
/// Whether this build has the MuJoCo engine, and its version ("2.2.2").
bool HaveMujoco();
std::string MujocoVersion();

#ifdef ASMC_WITH_MUJOCO
/// The MJCF of a platform (its parameters, ground and terrain), with the
/// given MuJoCo step and integrator.
std::string PlatformMjcf(const PlatformParams& p, const TerrainOptions& terrain, double timestep,
                         const std::string& integrator);

/// The state of one wheel's contact after a step.
struct WheelContact {
  /// The ground's normal force on the tyre, low-passed at 20 ms: while a
  /// tyre slides, MuJoCo's per-step normal force swings between 0 and
  /// several times the load around the right mean [N].
  double normal = 0.0;
  double normal_now = 0.0;  ///< the same, this step's [N]
  double slip = 0.0;      ///< (r omega - v) / max(|r omega|, |v|, 1e-3) [-]
  double friction = 0.0;  ///< the tyre's friction coefficient where it stands [-]
};

/// One platform in MuJoCo: its model and data, the wheel joints and the
/// chassis, the plant's axle friction applied as joint torque.
class MujocoPlant {
 public:
  /// Builds the model of `plant` for a loop of `control_period`; throws
  /// std::invalid_argument when it cannot (MuJoCo's message quoted, a joint
  /// or body not in the file, a timestep that does not divide the period).
  MujocoPlant(const Scenario& scenario, const PlatformParams& plant, double control_period);
  ~MujocoPlant();
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  /// Places the platform at the initial pose and speeds, at rest on the
  /// ground (settled for 0.2 s with the slope's gravity held upright).
  void Reset(const InitialState& initial);
  /// Holds the wheel torques `tau` (less the axle friction of `friction`,
  /// at each step's speeds) for one control period.
  void Advance(const double tau[2], const WheelModel<double>& friction);
  /// The reduced state: P0 (the wheel centres' midpoint), the chassis's
  /// heading (unwrapped), the wheel angles and speeds. Non-finite after
  /// MuJoCo found its state unstable.
  void Read(double x[kStateSize]) const;
  const WheelContact& Contact(int wheel) const { return contact_[wheel]; }
  /// The chassis's load changes by `scale` (a load event).
  void ScaleLoad(double scale);
  /// The static normal load of each wheel on flat ground [N].
  double StaticLoad(int wheel) const { return static_load_[wheel]; }
  int StepsPerPeriod() const { return steps_; }
  /// The position of P0 in the world [m] (x, y, z), for the path figure.
  void Position(double p[3]) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  WheelContact contact_[2];
  double static_load_[2] = {0.0, 0.0};
  int steps_ = 1;
  mutable double phi_ = 0.0;
  double normal_gain_ = 1.0;  ///< the normal force's filter gain per period
  void Sense(bool reset);
};
#endif

}  // namespace asmc::contact
