#include "core/batch_simulator.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <functional>
#include <numeric>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "core/batch_lanes.h"
#include "core/closed_loop.h"
#include "core/run_context.h"
#include "core/stop.h"

namespace asmc {
namespace {

using batch::LaneJob;

/// Steps until the last of the runs ends when `lanes` lanes take them
/// longest first, each lane the next run as its own ends: LaneLoop's
/// schedule.
double LaneMakespan(const std::vector<double>& steps, int lanes) {
  std::vector<double> ends(static_cast<std::size_t>(lanes), 0.0);  // a min-heap
  for (double s : steps) {
    std::pop_heap(ends.begin(), ends.end(), std::greater<>());
    ends.back() += s;
    std::push_heap(ends.begin(), ends.end(), std::greater<>());
  }
  return *std::max_element(ends.begin(), ends.end());
}

void RunLanes(const LoopConfig& config, const LawVariant& law, const Trajectory& trajectory,
              const LaneJob* jobs, int count, bool no_coriolis, RunMetrics* results, BatchIsa isa) {
  switch (isa) {
    case BatchIsa::kAvx512: {
      std::vector<double> steps(static_cast<std::size_t>(count));
      for (int i = 0; i < count; ++i) steps[static_cast<std::size_t>(i)] = jobs[i].timing.steps;
      return batch::RunLanesAvx512(config, law, trajectory, jobs, count, no_coriolis, results,
                                   LanesFor(BatchIsa::kAvx512, steps.data(), count));
    }
    case BatchIsa::kAvx2:
      return batch::RunLanesAvx2(config, law, trajectory, jobs, count, no_coriolis, results);
    case BatchIsa::kBaseline:
      break;
  }
  batch::RunLanesBaseline(config, law, trajectory, jobs, count, no_coriolis, results);
}

}  // namespace

int LanesFor(BatchIsa isa, const double* steps, int count) {
  // A step of 16 lanes costs about 1.7 steps of 8 (8.6 ms for 16 members
  // of paper-infinity in 16 lanes against 10.3 ms in 8, interleaved), so 16
  // lanes pay only where they stay busy: runs of equal length, more than 8
  // of them. Where control periods differ, the lanes of finished runs idle
  // until the longest of their group ends, and 8 lanes, refilled sooner,
  // win. Only the speed depends on the choice, never a bit of a result.
  constexpr double kStepCost16Over8 = 1.7;
  if (isa != BatchIsa::kAvx512 || count <= kBatchLanesAvx512 / 2) return kBatchLanes;
  std::vector<double> sorted(steps, steps + count);
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  return kStepCost16Over8 * LaneMakespan(sorted, kBatchLanesAvx512) <
                 LaneMakespan(sorted, kBatchLanesAvx512 / 2)
             ? kBatchLanesAvx512
             : kBatchLanesAvx512 / 2;
}

bool CpuHas(BatchIsa isa) {
  switch (isa) {
    case BatchIsa::kAvx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
    case BatchIsa::kAvx2:
      return __builtin_cpu_supports("avx2");
    case BatchIsa::kBaseline:
      return true;
  }
  return false;
}

BatchIsa BestBatchIsa() {
  static const BatchIsa best = CpuHas(BatchIsa::kAvx512) ? BatchIsa::kAvx512
                               : CpuHas(BatchIsa::kAvx2) ? BatchIsa::kAvx2
                                                         : BatchIsa::kBaseline;
  return best;
}

BatchIsa RunContext::Isa() const {
  if (!isa) return BestBatchIsa();
  if (!CpuHas(*isa))
    throw std::invalid_argument(std::string("this CPU cannot run the lanes built for ") + ToString(*isa));
  return *isa;
}

const char* ToString(BatchIsa isa) { return NameOf(kBatchIsaNames, isa); }

bool BatchCompatible(const PlatformParams* const* plants, int count) {
  if (count < 1) return false;
  const Friction<double> first = plants[0]->FrictionModel();
  for (int l = 1; l < count; ++l)
    if (!SameFrictionShape(first, plants[l]->FrictionModel())) return false;
  return true;
}

void SimulateMembers(const BatchMember* members, int count, const ControllerConfig& controller,
                     const PlatformParams& nominal, const Trajectory& trajectory, const SimOptions& options,
                     const MetricsOptions& metrics, const InitialState& initial, RunMetrics* results,
                     BatchIsa isa, const std::atomic<bool>* stop) {
  if (count < 1) throw InternalError("SimulateMembers: no member to simulate");
  std::vector<const PlatformParams*> plants(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) plants[static_cast<std::size_t>(i)] = members[i].plant;
  if (!BatchCompatible(plants.data(), count))
    throw InternalError(
        "SimulateMembers: the members differ in their friction shape (EvaluateEnsemble groups them)");
  const LawVariant law = controller.Active();
  LoopConfig config = LoopConfig::Make(SlidingModeModel::Make(controller, nominal), law, options, metrics, initial);
  config.stop = stop;
  for (int i = 0; i < count; ++i) config.events = config.events || (members[i].events && members[i].events->Any());
  bool no_coriolis = true;
  std::vector<LaneJob> jobs(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const BatchMember& m = members[i];
    const double ts = m.control_period > 0.0 ? m.control_period : options.control_period;
    LaneJob& job = jobs[static_cast<std::size_t>(i)];
    job.index = i;
    job.plant = MakeWheelModel(*m.plant);
    job.seed = m.noise_seed;
    const PlantEvents& events = m.events ? *m.events : options.events;
    job.timing = MakeTiming(config, ts, options.duration, options.substeps, events);
    if (config.events) job.after = MakeWheelModel(AfterEvents(*m.plant, events));
    if (m.reference) {
      if (static_cast<double>(m.reference->size()) != job.timing.steps)
        throw InternalError("SimulateMembers: a member's sampled reference does not cover its steps");
      job.reference = m.reference->data();
    }
    no_coriolis = no_coriolis && job.plant.no_coriolis;
  }
  // Longest runs first, so the lanes finish together.
  std::stable_sort(jobs.begin(), jobs.end(),
                   [](const LaneJob& a, const LaneJob& b) { return a.timing.steps > b.timing.steps; });
  RunLanes(config, law, trajectory, jobs.data(), count, no_coriolis, results, isa);
  // The lanes may have ended early: their results are incomplete.
  if (stop != nullptr && stop->load(std::memory_order_relaxed)) throw Stopped();
}

}  // namespace asmc
