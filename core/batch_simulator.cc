#include "core/batch_simulator.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <type_traits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/closed_loop.h"

namespace asmc {
namespace {

using V = Lanes<kBatchLanes>;
using M = LaneMask<kBatchLanes>;
using U = ULanes<kBatchLanes>;

/// Writes one plant into lane l of the packed model.
void SetLane(WheelModel<V>& m, int l, const WheelModel<double>& w) {
  m.h11.Set(l, w.h11);
  m.h12.Set(l, w.h12);
  m.inv11.Set(l, w.inv11);
  m.inv12.Set(l, w.inv12);
  m.mca.Set(l, w.mca);
  m.r.Set(l, w.r);
  m.c.Set(l, w.c);
  for (int i = 0; i < 2; ++i) {
    m.fv[i].Set(l, w.fv[i]);
    m.fs[i].Set(l, w.fs[i]);
    m.offset[i].Set(l, w.offset[i]);
  }
  SetFrictionLane(m.friction, l, w.friction);
  m.turn.Set(l, w.turn);
  m.has_turn = m.has_turn || w.has_turn;  // lanes without one add 0 exactly
}

/// One member as the lanes see it.
struct LaneJob {
  int index;  ///< where its result goes
  WheelModel<double> plant;
  std::uint64_t seed;
  LoopTiming<double> timing;
};

/// Copies a law state of one run into lane l of a lane state. Law states
/// hold only values (core/law.h), so the lane state is an array of lanes.
template <typename LaneState, typename OneState>
void SetLaneState(LaneState& lanes, int l, const OneState& one) {
  if constexpr (!std::is_empty_v<OneState>) {
    constexpr std::size_t n = sizeof(OneState) / sizeof(double);
    static_assert(sizeof(LaneState) == n * sizeof(V) && sizeof(OneState) == n * sizeof(double),
                  "a law state must hold only values");
    V lane_values[n];
    double values[n];
    std::memcpy(lane_values, &lanes, sizeof lanes);
    std::memcpy(values, &one, sizeof one);
    for (std::size_t k = 0; k < n; ++k) lane_values[k].Set(l, values[k]);
    std::memcpy(&lanes, lane_values, sizeof lanes);
  }
}

/// The lanes' loop for one law.
template <typename Law>
inline void LaneLoop(const LoopConfig& config, const Law& law, const Trajectory& trajectory, const LaneJob* jobs,
                     int count, bool no_coriolis, RunMetrics* results) {
  WheelModel<V> plant{};
  plant.no_coriolis = no_coriolis;
  plant.friction = FrictionAs<V>(jobs[0].plant.friction);  // the shape every lane shares
  LoopTiming<V> timing;
  U seeds(0ULL);
  LoopState<V, Law> st;
  ResetLoop(config, law, st);
  LoopState<double, Law> fresh;
  ResetLoop(config, law, fresh);
  int member[kBatchLanes];
  int next = 0;
  M busy;

  // Starts the next job in lane l, or leaves the lane idle.
  auto load = [&](int l) {
    if (next >= count) {
      member[l] = -1;
      busy.Set(l, false);
      return;
    }
    const LaneJob& job = jobs[next];
    member[l] = next++;
    busy.Set(l, true);
    SetLane(plant, l, job.plant);
    seeds.Set(l, job.seed);
    timing.ts.Set(l, job.timing.ts);
    timing.h.Set(l, job.timing.h);
    timing.steps.Set(l, job.timing.steps);
    timing.clock.ts.Set(l, job.timing.clock.ts);
    timing.clock.tail_start.Set(l, job.timing.clock.tail_start);
    for (int j = 0; j < kStateSize; ++j) st.x[j].Set(l, fresh.x[j]);
    SetLaneState(st.law, l, fresh.law);
    for (int i = 0; i < 2; ++i) st.pending[i].Set(l, fresh.pending[i]);
    st.n.Set(l, 0.0);
    ForEachMetricField(st.metrics, fresh.metrics, [l](V& lanes, const double& v) { lanes.Set(l, v); });
  };
  for (int l = 0; l < kBatchLanes; ++l) load(l);
  if (count > 0) {
    // Idle lanes run a harmless copy of the first plant.
    for (int l = 0; l < kBatchLanes; ++l)
      if (member[l] < 0) SetLane(plant, l, jobs[0].plant);
  }

  ReferenceT<V> ref{};  // idle lanes keep zeros
  while (AnyLane(busy)) {
    const V t = st.n * timing.ts;
    // One reference for all lanes while their clocks agree; else one each.
    int first = 0;
    while (!busy[first]) ++first;
    bool same = true;
    for (int l = 0; l < kBatchLanes; ++l) same = same && (!busy[l] || t[l] == t[first]);
    if (same) {
      const ReferencePoint r = trajectory.Eval(t[first]);
      for (int i = 0; i < 2; ++i) {
        ref.p[i] = V(r.p[i]);
        ref.v[i] = V(r.v[i]);
        ref.a[i] = V(r.a[i]);
      }
    } else {
      for (int l = 0; l < kBatchLanes; ++l) {
        if (!busy[l]) continue;
        const ReferencePoint r = trajectory.Eval(t[l]);
        for (int i = 0; i < 2; ++i) {
          ref.p[i].Set(l, r.p[i]);
          ref.v[i].Set(l, r.v[i]);
          ref.a[i].Set(l, r.a[i]);
        }
      }
    }
    const StepOutcome<V> out = ClosedLoopStep(config, law, plant, timing, seeds, ref, t, busy, st);
    const M stopped = out.bad_output || out.beyond || out.bad_state;
    const M done = busy && (stopped || st.n >= timing.steps);
    if (AnyLane(done)) {
      for (int l = 0; l < kBatchLanes; ++l) {
        if (!done[l]) continue;
        const LaneJob& job = jobs[member[l]];
        const bool diverged = stopped[l] != 0;
        std::string reason;
        double error = config.divergence_bound;
        if (diverged) {
          reason = DivergenceReason(out.bad_output[l] != 0, out.beyond[l] != 0, t[l]);
          if (!out.bad_output[l] && out.beyond[l]) error = out.error[l];
        }
        MetricsState<double> one;
        ForEachMetricField(one, st.metrics, [l](double& v, const V& lanes) { v = lanes[l]; });
        results[job.index] = FinishMetrics(config.metrics, job.timing.clock, one,
                                           static_cast<long>(job.timing.steps), diverged, reason, error);
        results[job.index].layer_slope = LayerSlope(config.model, law, job.plant, job.timing.ts);
        load(l);
      }
    }
    // Idle lanes stay at the start so they carry no NaN along.
    for (int j = 0; j < kStateSize; ++j) st.x[j] = Select(busy, st.x[j], V(fresh.x[j]));
  }
}

/// The lanes' loop of the law a run uses, chosen once, outside the loop,
/// compiled three times: for AVX-512 (8 doubles to a register), AVX2 (two
/// registers) and the x86-64 baseline (SSE2). SimulateMembers runs the one
/// the CPU has (or the one SetBatchIsa asks for). `flatten` inlines the step
/// into each, so it is vectorised for that instruction set; the results are
/// the same bits (no FMA contraction, the same polynomials; docs/simd.md).
/// Sanitizer builds leave inlining to the compiler (ASMC_NO_FLATTEN).
#if defined(ASMC_NO_FLATTEN)
#define ASMC_LANES_FLATTEN
#else
#define ASMC_LANES_FLATTEN flatten,
#endif
#define ASMC_RUN_LANES_BODY                                                                                \
  VisitLaw(law, [&](const auto& l) { LaneLoop(config, l, trajectory, jobs, count, no_coriolis, results); })

__attribute__((ASMC_LANES_FLATTEN target("avx512f"))) void RunLanesAvx512(
    const LoopConfig& config, const LawVariant& law, const Trajectory& trajectory, const LaneJob* jobs, int count,
    bool no_coriolis, RunMetrics* results) {
  ASMC_RUN_LANES_BODY;
}
__attribute__((ASMC_LANES_FLATTEN target("avx2"))) void RunLanesAvx2(
    const LoopConfig& config, const LawVariant& law, const Trajectory& trajectory, const LaneJob* jobs, int count,
    bool no_coriolis, RunMetrics* results) {
  ASMC_RUN_LANES_BODY;
}
__attribute__((ASMC_LANES_FLATTEN used)) void RunLanesBaseline(
    const LoopConfig& config, const LawVariant& law, const Trajectory& trajectory, const LaneJob* jobs, int count,
    bool no_coriolis, RunMetrics* results) {
  ASMC_RUN_LANES_BODY;
}
#undef ASMC_RUN_LANES_BODY
#undef ASMC_LANES_FLATTEN

std::atomic<int> g_isa_asked{-1};  ///< a BatchIsa, or -1: the best the CPU has

void RunLanes(const LoopConfig& config, const LawVariant& law, const Trajectory& trajectory, const LaneJob* jobs,
              int count, bool no_coriolis, RunMetrics* results) {
  switch (ActiveBatchIsa()) {
    case BatchIsa::kAvx512:
      return RunLanesAvx512(config, law, trajectory, jobs, count, no_coriolis, results);
    case BatchIsa::kAvx2:
      return RunLanesAvx2(config, law, trajectory, jobs, count, no_coriolis, results);
    case BatchIsa::kBaseline:
      break;
  }
  RunLanesBaseline(config, law, trajectory, jobs, count, no_coriolis, results);
}

}  // namespace

bool CpuHas(BatchIsa isa) {
  switch (isa) {
    case BatchIsa::kAvx512:
      return __builtin_cpu_supports("avx512f");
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
  return CpuHas(BatchIsa::kAvx512) ? BatchIsa::kAvx512 : CpuHas(BatchIsa::kAvx2) ? BatchIsa::kAvx2 : BatchIsa::kBaseline;
}

bool SetBatchIsa(std::optional<BatchIsa> isa) {
  if (isa && !CpuHas(*isa)) return false;
  g_isa_asked.store(isa ? static_cast<int>(*isa) : -1, std::memory_order_relaxed);
  return true;
}

const char* ToString(BatchIsa isa) {
  switch (isa) {
    case BatchIsa::kAvx512:
      return "avx512f";
    case BatchIsa::kAvx2:
      return "avx2";
    case BatchIsa::kBaseline:
      return "baseline";
  }
  return "?";
}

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
    throw InternalError("SimulateMembers: the members differ in their friction shape (EvaluateEnsemble groups them)");
  if (std::string m = options.Validate(); !m.empty()) throw std::invalid_argument("simulation." + m);
  if (std::string m = metrics.Validate(); !m.empty()) throw std::invalid_argument("metrics." + m);
  if (std::string m = initial.Validate(); !m.empty()) throw std::invalid_argument("initial." + m);
  if (std::string m = controller.Validate(); !m.empty()) throw std::invalid_argument("controller." + m);
  if (std::string m = nominal.Validate(); !m.empty()) throw std::invalid_argument("nominal." + m);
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
    job.timing = MakeTiming(own.control_period, own.duration, own.substeps);
    no_coriolis = no_coriolis && job.plant.no_coriolis;
  }
  // Longest runs first, so the lanes finish together.
  std::stable_sort(jobs.begin(), jobs.end(),
                   [](const LaneJob& a, const LaneJob& b) { return a.timing.steps > b.timing.steps; });
  const LawVariant law = controller.Active();
  const LoopConfig config =
      LoopConfig::Make(SlidingModeModel::Make(controller, nominal), law, options, metrics, initial);
  RunLanes(config, law, trajectory, jobs.data(), count, no_coriolis, results);
}

}  // namespace asmc
