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
#include "core/stop.h"

namespace asmc {
namespace {

using batch::LaneJob;

std::atomic<int> g_isa_asked{-1};  ///< a BatchIsa, or -1: the best the CPU has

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
              const LaneJob* jobs, int count, bool no_coriolis, RunMetrics* results) {
  switch (ActiveBatchIsa()) {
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

BatchIsa ActiveBatchIsa() {
  const int asked = g_isa_asked.load(std::memory_order_relaxed);
  if (asked >= 0) return static_cast<BatchIsa>(asked);
  return CpuHas(BatchIsa::kAvx512) ? BatchIsa::kAvx512
         : CpuHas(BatchIsa::kAvx2) ? BatchIsa::kAvx2
                                   : BatchIsa::kBaseline;
}

bool SetBatchIsa(std::optional<BatchIsa> isa) {
  if (isa && !CpuHas(*isa)) return false;
  g_isa_asked.store(isa ? static_cast<int>(*isa) : -1, std::memory_order_relaxed);
  return true;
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
                     const MetricsOptions& metrics, const InitialState& initial, RunMetrics* results) {
  if (count < 1) throw InternalError("SimulateMembers: no member to simulate");
  std::vector<const PlatformParams*> plants(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) plants[static_cast<std::size_t>(i)] = members[i].plant;
  if (!BatchCompatible(plants.data(), count))
    throw InternalError(
        "SimulateMembers: the members differ in their friction shape (EvaluateEnsemble groups them)");
  if (std::string m = options.Validate(); !m.empty()) throw std::invalid_argument("simulation." + m);
  if (std::string m = metrics.Validate(); !m.empty()) throw std::invalid_argument("metrics." + m);
  if (std::string m = initial.Validate(); !m.empty()) throw std::invalid_argument("initial." + m);
  if (std::string m = controller.Validate(); !m.empty()) throw std::invalid_argument("controller." + m);
  if (std::string m = nominal.Validate(); !m.empty()) throw std::invalid_argument("nominal." + m);
  const LawVariant law = controller.Active();
  LoopConfig config = LoopConfig::Make(SlidingModeModel::Make(controller, nominal), law, options, metrics, initial);
  for (int i = 0; i < count; ++i) config.events = config.events || (members[i].events && members[i].events->Any());
  bool no_coriolis = true;
  std::vector<LaneJob> jobs(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const BatchMember& m = members[i];
    if (std::string msg = m.plant->Validate(); !msg.empty()) throw std::invalid_argument("plant." + msg);
    SimOptions own = options;
    if (m.control_period > 0.0) own.control_period = m.control_period;
    if (std::string msg = own.Validate(); !msg.empty()) throw std::invalid_argument("simulation." + msg);
    LaneJob& job = jobs[static_cast<std::size_t>(i)];
    job.index = i;
    job.plant = MakeWheelModel(*m.plant);
    job.seed = m.noise_seed;
    const PlantEvents& events = m.events ? *m.events : options.events;
    if (Problem p = events.Validate()) throw std::invalid_argument("events." + std::string(p));
    job.timing = MakeTiming(config, own.control_period, own.duration, own.substeps, events);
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
  RunLanes(config, law, trajectory, jobs.data(), count, no_coriolis, results);
  ThrowIfStopRequested();  // the lanes may have ended early: their results are incomplete
}

}  // namespace asmc
