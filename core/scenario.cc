#include "core/scenario.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "core/batch_simulator.h"
#include "core/parallel.h"
#include "core/reference_cache.h"

namespace asmc {

const char* ToString(TrajectoryType t) { return NameOf(kTrajectoryTypeNames, t); }

bool ParseTrajectoryType(const std::string& text, TrajectoryType* out) {
  return ParseNamed(kTrajectoryTypeNames, text, out);
}

std::unique_ptr<Trajectory> MakeTrajectory(const TrajectoryConfig& config) {
  switch (config.type) {
    case TrajectoryType::kInfinity:
    case TrajectoryType::kCircle: {
      if (std::string msg = config.shape.Validate(); !msg.empty())
        throw std::invalid_argument("trajectory." + msg);
      if (config.type == TrajectoryType::kInfinity) return std::make_unique<InfinityTrajectory>(config.shape);
      return std::make_unique<CircleTrajectory>(config.shape);
    }
    case TrajectoryType::kWaypoints:
      return std::make_unique<SplineTrajectory>(config.t, config.x, config.y);
  }
  throw std::invalid_argument("trajectory.type: unknown");
}

Problem Scenario::Validate() const {
  if (Problem p = plant.Validate()) return p.In("plant");
  if (Problem p = nominal.Validate()) return p.In("nominal");
  if (Problem p = controller.Validate()) return p.In("controller");
  if (trajectory.type != TrajectoryType::kWaypoints) {
    if (Problem p = trajectory.shape.Validate()) return p.In("trajectory");
  } else if (trajectory.t.size() < 2) {
    return {"trajectory.file", "a waypoint file with at least 2 points is required"};
  }
  if (Problem p = simulation.Validate()) return p.In("simulation");
  if (Problem p = initial.Validate()) return p.In("initial");
  if (Problem p = metrics.Validate()) return p.In("metrics");
  if (Problem p = ensemble.Validate()) return p.In("ensemble");
  if (ensemble.DrawsControlPeriod() && ensemble.control_period.hi > simulation.duration)
    return {"ensemble.control_period", "the upper end must not exceed simulation.duration"};
  if (Problem p = record.Validate()) return p.In("record");
  if (Problem p = contact.Validate()) return p.In("plant");
  if (Problem p = terrain.Validate()) return p.In("terrain");
  if (Problem p = faults.Validate()) return p.In("faults");
  if (contact.engine == PlantEngine::kReduced && !terrain.Flat())
    return {"terrain", "needs plant.engine: mujoco (the reduced engine has no ground: a slope, patches or bumps)"};
  if (!contact.mjcf.empty() && contact.engine != PlantEngine::kMujoco)
    return {"plant.mjcf", "needs plant.engine: mujoco"};
  return {};
}

RunResult RunScenario(const Scenario& scenario, const PlatformParams* plant, std::uint64_t noise_seed,
                      std::vector<LogRow>* log, const PlantEvents* events, const ProgressHook* progress,
                      std::vector<ContactRow>* contact_log) {
  const PlatformParams& p = plant ? *plant : scenario.plant;
  if (std::string m = p.Validate(); !m.empty()) throw std::invalid_argument("plant." + m);
  if (scenario.contact.engine != PlantEngine::kReduced)
    return PlantEngineOf(scenario.contact.engine).run(scenario, p, noise_seed, log, contact_log, events, progress);
  const auto controller = MakeController(scenario.controller, scenario.nominal);
  const auto trajectory = MakeTrajectory(scenario.trajectory);
  SimOptions sim = scenario.simulation;
  if (noise_seed != 0) sim.noise.seed = noise_seed;
  if (events && events->Any()) sim.events = *events;
  const WheelModel<double> after = MakeWheelModel(AfterEvents(p, sim.events));
  RunResult r = Simulate(MakeWheelModel(p), *controller, *trajectory, sim, scenario.metrics, scenario.initial, log,
                         &after, progress, contact_log);
  r.metrics.traction_peak = StaticTractionShare(p, r.metrics.torque_peak_wheel);
  return r;
}

std::vector<LogSample> RecordScenarioLog(const Scenario& scenario) {
  if (std::string m = scenario.Validate(); !m.empty()) throw std::invalid_argument(m);
  const WheelModel<double> plant = MakeWheelModel(scenario.plant);
  if (scenario.record.excitation != ExcitationType::kClosedLoop)
    return RecordOpenLoop(plant, scenario.record, scenario.initial);
  const auto controller = MakeController(scenario.controller, scenario.nominal);
  const auto trajectory = MakeTrajectory(scenario.trajectory);
  const WheelModel<double> after = MakeWheelModel(AfterEvents(scenario.plant, scenario.simulation.events));
  return RecordClosedLoop(plant, *controller, *trajectory, scenario.simulation, scenario.metrics,
                          scenario.record, scenario.initial, &after);
}

Scenario PaperScenario(TrajectoryType type) {
  Scenario sc;
  sc.trajectory.type = type;
  sc.name = type == TrajectoryType::kCircle ? "paper-circle" : "paper-infinity";
  sc.description = type == TrajectoryType::kCircle
                       ? "Circle, A = 1.5 m, P = 30 s; Table 2 upper plant with friction; Table 3 gains, Lambda = I"
                       : "Lemniscate of Gerono, A = 1.5 m, P = 30 s; Table 2 upper plant with friction; Table 3 "
                         "gains, Lambda = I";
  sc.plant = PaperUpperPlatform();
  sc.nominal = PaperNominalPlatform();
  return sc;  // the controller, trajectory, simulation and box defaults are the paper's
}

std::vector<RunMetrics> EvaluateEnsemble(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                         int threads, EnsemblePath* path, const RunContext& context) {
  if (context.runner) return context.runner(scenario, members, threads, path, context);
  return EvaluateEnsembleHere(scenario, members, threads, path, context);
}

namespace {

/// What the lanes take for granted, checked once for an evaluation: the
/// loop's options, the controller and its model, and each member's plant,
/// control period and events.
void CheckEnsembleRun(const Scenario& scenario, const std::vector<EnsembleMember>& members) {
  if (std::string m = scenario.simulation.Validate(); !m.empty()) throw std::invalid_argument("simulation." + m);
  if (std::string m = scenario.metrics.Validate(); !m.empty()) throw std::invalid_argument("metrics." + m);
  if (std::string m = scenario.initial.Validate(); !m.empty()) throw std::invalid_argument("initial." + m);
  if (std::string m = scenario.controller.Validate(); !m.empty()) throw std::invalid_argument("controller." + m);
  if (std::string m = scenario.nominal.Validate(); !m.empty()) throw std::invalid_argument("nominal." + m);
  for (const EnsembleMember& m : members) {
    if (std::string msg = m.plant.Validate(); !msg.empty()) throw std::invalid_argument("plant." + msg);
    if (m.control_period > 0.0 && m.control_period != scenario.simulation.control_period) {
      SimOptions own = scenario.simulation;
      own.control_period = m.control_period;
      if (std::string msg = own.Validate(); !msg.empty()) throw std::invalid_argument("simulation." + msg);
    }
    if (m.events.Any())
      if (Problem p = m.events.Validate()) throw std::invalid_argument("events." + std::string(p));
  }
}

std::vector<RunMetrics> EvaluateChecked(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                        int threads, EnsemblePath* path, const RunContext& context);

}  // namespace

std::vector<RunMetrics> EvaluateEnsembleHere(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                             int threads, EnsemblePath* path, const RunContext& context) {
  CheckEnsembleRun(scenario, members);
  if (scenario.contact.engine != PlantEngine::kReduced) {
    if (path) *path = EnsemblePath{0, static_cast<int>(members.size()), 1};
    return PlantEngineOf(scenario.contact.engine).evaluate(scenario, members, threads, context);
  }
  std::vector<RunMetrics> results = EvaluateChecked(scenario, members, threads, path, context);
  for (std::size_t i = 0; i < results.size(); ++i)
    results[i].traction_peak = StaticTractionShare(members[i].plant, results[i].torque_peak_wheel);
  return results;
}

namespace {

std::vector<RunMetrics> EvaluateChecked(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                        int threads, EnsemblePath* path, const RunContext& context) {
  const int n = static_cast<int>(members.size());
  if (path) *path = EnsemblePath{};
  if (n == 0) return {};
  // Members of different friction shapes cannot share lanes: evaluate each
  // group on its own, in the lanes, and put the results back in order.
  std::vector<int> group(members.size(), -1);
  std::vector<Friction<double>> shapes;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const Friction<double> f = members[i].plant.FrictionModel();
    for (std::size_t g = 0; g < shapes.size() && group[i] < 0; ++g)
      if (SameFrictionShape(shapes[g], f)) group[i] = static_cast<int>(g);
    if (group[i] < 0) {
      group[i] = static_cast<int>(shapes.size());
      shapes.push_back(f);
    }
  }
  if (shapes.size() > 1) {
    std::vector<RunMetrics> results(members.size());
    for (std::size_t g = 0; g < shapes.size(); ++g) {
      std::vector<EnsembleMember> subset;
      std::vector<std::size_t> where;
      for (std::size_t i = 0; i < members.size(); ++i)
        if (group[i] == static_cast<int>(g)) subset.push_back(members[i]), where.push_back(i);
      EnsemblePath sub;
      std::vector<RunMetrics> part = EvaluateChecked(scenario, subset, threads, &sub, context);
      for (std::size_t k = 0; k < where.size(); ++k) results[where[k]] = std::move(part[k]);
      if (path) path->lane_members += sub.lane_members, path->scalar_members += sub.scalar_members;
    }
    if (path) path->groups = static_cast<int>(shapes.size());
    return results;
  }
  if (path) path->lane_members = n, path->groups = 1;
  // Chunks of members, each streamed through the lanes of one thread. A
  // member's result does not depend on its chunk or lane, so the split may
  // follow the thread count; longest runs are dealt first, round-robin.
  if (threads <= 0) threads = HardwareThreads();
  // At least 8 members to a thread (the AVX-512 build runs a chunk of 8 in
  // 8 lanes); chunks of 4 lane groups or more beyond that.
  const BatchIsa isa = context.Isa();
  const int lanes = BatchLanes(isa);
  const int by_threads = std::min(threads, (n + kBatchLanes - 1) / kBatchLanes);
  const int chunks = std::max(1, std::max(by_threads, n / (4 * lanes)));
  auto ts_of = [&](const EnsembleMember& m) {
    return m.control_period > 0.0 ? m.control_period : scenario.simulation.control_period;
  };
  auto steps_of = [&](const EnsembleMember& m) {
    return std::lround(scenario.simulation.duration / ts_of(m));
  };
  std::vector<int> order(members.size());
  for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return steps_of(members[static_cast<std::size_t>(a)]) > steps_of(members[static_cast<std::size_t>(b)]);
  });
  std::vector<std::vector<int>> chunk_members(static_cast<std::size_t>(chunks));
  for (int k = 0; k < n; ++k) chunk_members[static_cast<std::size_t>(k % chunks)].push_back(order[k]);

  const auto trajectory = MakeTrajectory(scenario.trajectory);
  std::vector<RunMetrics> results(members.size());
  ParallelFor(chunks, threads, [&](int c) {
    const auto& idx = chunk_members[static_cast<std::size_t>(c)];
    std::vector<BatchMember> batch(idx.size());
    // Sampled references from the second request for a control period on:
    // a tuning job's later candidates, or the other members of one period
    // (core/reference_cache.h).
    std::vector<std::shared_ptr<const SampledReference>> tables(idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const EnsembleMember& m = members[static_cast<std::size_t>(idx[k])];
      tables[k] = CachedReference(scenario.trajectory, *trajectory, ts_of(m), steps_of(m));
      batch[k] = {&m.plant, m.noise_seed, m.control_period, m.events.Any() ? &m.events : nullptr, tables[k].get()};
    }
    std::vector<RunMetrics> out(idx.size());
    SimulateMembers(batch.data(), static_cast<int>(batch.size()), scenario.controller, scenario.nominal,
                    *trajectory, scenario.simulation, scenario.metrics, scenario.initial, out.data(), isa,
                    context.stop);
    for (std::size_t k = 0; k < idx.size(); ++k) results[static_cast<std::size_t>(idx[k])] = std::move(out[k]);
  });
  return results;
}

}  // namespace

std::vector<RunMetrics> EvaluateEnsembleScalar(const Scenario& scenario,
                                               const std::vector<EnsembleMember>& members, int threads) {
  if (scenario.contact.engine != PlantEngine::kReduced)
    return EvaluateEnsembleHere(scenario, members, threads, nullptr, RunContext{});
  const auto controller = MakeController(scenario.controller, scenario.nominal);
  const auto trajectory = MakeTrajectory(scenario.trajectory);
  std::vector<RunMetrics> results(members.size());
  ParallelFor(static_cast<int>(members.size()), threads, [&](int i) {
    const EnsembleMember& m = members[static_cast<std::size_t>(i)];
    SimOptions sim = scenario.simulation;
    sim.noise.seed = m.noise_seed;
    if (m.control_period > 0.0) sim.control_period = m.control_period;
    if (m.events.Any()) sim.events = m.events;
    const WheelModel<double> after = MakeWheelModel(AfterEvents(m.plant, sim.events));
    results[static_cast<std::size_t>(i)] = Simulate(MakeWheelModel(m.plant), *controller, *trajectory, sim,
                                                    scenario.metrics, scenario.initial, nullptr, &after)
                                               .metrics;
    results[static_cast<std::size_t>(i)].traction_peak =
        StaticTractionShare(m.plant, results[static_cast<std::size_t>(i)].torque_peak_wheel);
  });
  return results;
}

}  // namespace asmc
