#pragma once
/// The engines a scenario's plant can run on (core/contact.h). The reduced
/// engine is core's own (Simulate, the lock-step lanes); another engine is
/// an implementation a library registers once, before any job runs
/// (contact/engine.h, RegisterMujocoEngine: the asmc program, the Python
/// module and the tests do it at their start). RunScenario and
/// EvaluateEnsemble then send a scenario of that engine to it.

#include <cstdint>
#include <memory>
#include <vector>

#include "core/contact.h"
#include "core/run_context.h"
#include "core/simulator.h"

namespace asmc {

struct Scenario;
struct EnsembleMember;

/// What a run of another engine gives beside the log: per control step the
/// true tracking error, each wheel's slip ratio and the odometry's error.
struct ContactRow {
  double e_true[2];  ///< the true tracking error at Pc [m]
  double slip[2];    ///< (r omega - v_contact) / max(|r omega|, |v_contact|, 1e-3), per wheel [-]
  double drift;      ///< |odometry position - true position| [m] (0 without odometry)
};

/// A plant advanced one control period at a time, by a caller that owns the
/// loop (the real-time plant of deploy/hil_plant.h).
class PlantStepper {
 public:
  virtual ~PlantStepper() = default;
  /// The reduced state (core/model.h's order).
  virtual void Read(double x[kStateSize]) const = 0;
  /// Holds `tau` over one period against the axle friction of `friction`.
  virtual void Advance(const double tau[2], const WheelModel<double>& friction) = 0;
  /// A load event: the chassis's mass and inertia times `scale` from now on.
  virtual void ScaleLoad(double scale) = 0;
};

struct PlantEngineImpl {
  /// Builds the scenario's model once (its plant, the ground); throws
  /// std::invalid_argument with the reason when it cannot (a model file the
  /// engine cannot load, a named joint it lacks, a timestep that does not
  /// divide the control period).
  void (*check)(const Scenario& scenario);
  /// One run of `plant` (a member's, or the scenario's), as RunScenario.
  RunResult (*run)(const Scenario& scenario, const PlatformParams& plant, std::uint64_t noise_seed,
                   std::vector<LogRow>* log, std::vector<ContactRow>* contact_log, const PlantEvents* events,
                   const ProgressHook* progress);
  /// Every member, as EvaluateEnsembleHere; result i is member i's.
  std::vector<RunMetrics> (*evaluate)(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                      int threads, const RunContext& context);
  /// The scenario's plant at rest at its initial state, for a loop that
  /// steps it every `control_period`.
  std::unique_ptr<PlantStepper> (*stepper)(const Scenario& scenario, double control_period);
};

/// Registers the engine's implementation (the same one again is no change).
void RegisterPlantEngine(PlantEngine engine, const PlantEngineImpl& impl);
/// The registered implementation; throws std::invalid_argument with how to
/// get it (plant.engine: mujoco in a build without MuJoCo) when none is.
const PlantEngineImpl& PlantEngineOf(PlantEngine engine);

}  // namespace asmc
