#pragma once
/// A scenario: the true plant, the controller's nominal model, the
/// controller, the reference, the simulation and metric options, and the
/// uncertainty ensemble used for tuning and validation. It is plain data;
/// reading it from files is the front end's job.

#include <memory>
#include <string>
#include <vector>

#include "core/contact.h"
#include "core/named.h"
#include "core/controller.h"
#include "core/ensemble.h"
#include "core/faults.h"
#include "core/log_recorder.h"
#include "core/platform.h"
#include "core/plant_engine.h"
#include "core/run_context.h"
#include "core/simulator.h"
#include "core/trajectory.h"

namespace asmc {

enum class TrajectoryType { kInfinity, kCircle, kWaypoints };
inline constexpr std::array<Named<TrajectoryType>, 3> kTrajectoryTypeNames = {
    {{"infinity", TrajectoryType::kInfinity}, {"circle", TrajectoryType::kCircle}, {"waypoints", TrajectoryType::kWaypoints}}};
const char* ToString(TrajectoryType t);
bool ParseTrajectoryType(const std::string& text, TrajectoryType* out);

struct TrajectoryConfig {
  TrajectoryType type = TrajectoryType::kInfinity;
  PeriodicShape shape;
  std::string file;             ///< waypoint CSV path (kept for reports)
  std::vector<double> t, x, y;  ///< waypoints, loaded by the front end
};

/// Throws std::invalid_argument when the config cannot make a trajectory.
std::unique_ptr<Trajectory> MakeTrajectory(const TrajectoryConfig& config);

struct Scenario {
  std::string name = "custom";
  std::string description;
  PlatformParams plant = PaperUpperPlatform();
  PlatformParams nominal = PaperNominalPlatform();
  ControllerConfig controller;
  TrajectoryConfig trajectory;
  SimOptions simulation;
  InitialState initial;
  MetricsOptions metrics;
  EnsembleSpec ensemble;
  RecordOptions record;  ///< how `asmc simulate --record-log` records a wheel log
  ContactModel contact;   ///< the plant engine (plant.engine) and its model (core/contact.h)
  TerrainOptions terrain;  ///< the ground, for the MuJoCo engine
  FaultOptions faults;     ///< the real-time link's faults (plant-server, hil)

  /// Empty when valid, else the problem keyed "section.key".
  Problem Validate() const;
};

/// The paper scenarios of docs/equations.md section 5 (also scenarios/*.yaml, which
/// a test keeps equal to these): the lemniscate and the circle, A = 1.5 m,
/// P = 30 s, the Table 2 upper plant with friction, the Table 1 nominal
/// model, Table 3 gains with Lambda = I, sign switching.
Scenario PaperScenario(TrajectoryType type);

/// Runs the scenario's closed loop on `plant` (the scenario's own plant when
/// null) with the given noise seed (the scenario's when 0) and a member's
/// events (the scenario's when null or none).
RunResult RunScenario(const Scenario& scenario, const PlatformParams* plant = nullptr,
                      std::uint64_t noise_seed = 0, std::vector<LogRow>* log = nullptr,
                      const PlantEvents* events = nullptr, const ProgressHook* progress = nullptr,
                      std::vector<ContactRow>* contact_log = nullptr);

/// Records a wheel log of the scenario's plant with its record options:
/// open-loop multisine or chirp torques, or the closed loop tracking the
/// reference. Throws std::invalid_argument on invalid options.
std::vector<LogSample> RecordScenarioLog(const Scenario& scenario);

/// Which path evaluated an ensemble's members.
struct EnsemblePath {
  int lane_members = 0;    ///< members run in the lock-step lanes
  int scalar_members = 0;  ///< members run one at a time
  int groups = 0;          ///< friction shapes, each a lane run of its own
};

/// Runs the scenario on every member, in parallel on `threads` threads
/// (0 = all cores); result i belongs to member i whatever the thread count.
/// Every member runs in the lock-step lanes; `path`, when given, says so.
/// With a runner in the context (core/run_context.h), that runner
/// evaluates; the context's stop request ends it with Stopped. The options,
/// the controller and every member are checked once per call
/// (std::invalid_argument naming the key), not again per member or group.
std::vector<RunMetrics> EvaluateEnsemble(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                         int threads, EnsemblePath* path = nullptr, const RunContext& context = {});

/// The same, always in this process: what a runner calls for its own share.
std::vector<RunMetrics> EvaluateEnsembleHere(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                             int threads, EnsemblePath* path = nullptr,
                                             const RunContext& context = {});

/// The same, one member at a time through Simulate(): the reference the
/// lock-step batch of EvaluateEnsemble is checked and measured against.
std::vector<RunMetrics> EvaluateEnsembleScalar(const Scenario& scenario,
                                               const std::vector<EnsembleMember>& members, int threads);

}  // namespace asmc
