#pragma once
/// The lock-step loop of core/batch_simulator.cc, for the three files that
/// compile it for one instruction set each (batch_lanes_*.cc), so that the
/// three builds compile in parallel. Not an interface: only
/// batch_simulator.cc calls these. The loop's functions sit in an unnamed
/// namespace, so each file keeps its own copies, compiled for its own
/// instruction set, and none leaks into another through the linker.

#include <cstdint>
#include <cstring>
#include <type_traits>

#include "core/batch_simulator.h"
#include "core/closed_loop.h"

/// What a flattened build keeps out of line (the start and end of a run);
/// batch_lanes_baseline.cc, which is not flattened, keeps them inline.
#ifndef ASMC_LANES_COLD
#define ASMC_LANES_COLD __attribute__((noinline))
#endif

/// The doubles to a vector register in the lanes of this file: 8 (one zmm)
/// in batch_lanes_avx512.cc, 4 elsewhere (docs/simd.md).
#ifndef ASMC_LANE_WIDTH
#define ASMC_LANE_WIDTH 4
#endif

namespace asmc::batch {

/// One member as the lanes see it.
struct LaneJob {
  int index;  ///< where its result goes
  WheelModel<double> plant;
  WheelModel<double> after;  ///< the plant after the run's events (when the loop has events)
  std::uint64_t seed;
  LoopTiming<double> timing;
  const ReferencePoint* reference = nullptr;  ///< Eval(n Ts) for n < steps, or null
};

/// The lanes' loop of the law a run uses, chosen once, outside the loop:
/// one for each instruction set (docs/simd.md). Each is built with
/// `flatten`, which inlines the whole step into it, so that it is
/// vectorised for that instruction set; the results are the same bits.
/// The AVX-512 build runs `lanes` = 16 or 8 lanes, in vectors of 8 doubles.
void RunLanesAvx512(const LoopConfig& config, const LawVariant& law, const Trajectory& trajectory,
                    const LaneJob* jobs, int count, bool no_coriolis, RunMetrics* results, int lanes);
void RunLanesAvx2(const LoopConfig& config, const LawVariant& law, const Trajectory& trajectory,
                  const LaneJob* jobs, int count, bool no_coriolis, RunMetrics* results);
void RunLanesBaseline(const LoopConfig& config, const LawVariant& law, const Trajectory& trajectory,
                      const LaneJob* jobs, int count, bool no_coriolis, RunMetrics* results);

namespace {

/// Writes one plant into lane l of the packed model.
template <typename V>
inline void SetLane(WheelModel<V>& m, int l, const WheelModel<double>& w) {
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

/// Copies a law state of one run into lane l of a lane state. Law states
/// hold only values (core/law.h), so the lane state is an array of lanes.
template <typename V, typename LaneState, typename OneState>
inline void SetLaneState(LaneState& lanes, int l, const OneState& one) {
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

/// The lanes' loop for one law, kLanes members side by side.
template <int kLanes, typename Law>
inline void LaneLoop(const LoopConfig& config, const Law& law, const Trajectory& trajectory,
                     const LaneJob* jobs, int count, bool no_coriolis, RunMetrics* results) {
  using V = Lanes<kLanes, ASMC_LANE_WIDTH>;
  using M = LaneMask<kLanes, ASMC_LANE_WIDTH>;
  using U = ULanes<kLanes, ASMC_LANE_WIDTH>;
  WheelModel<V> plant{};
  plant.no_coriolis = no_coriolis;
  plant.friction = FrictionAs<V>(jobs[0].plant.friction);  // the shape every lane shares
  WheelModel<V> after = plant;  // the plants after their events (config.events)
  LoopTiming<V> timing;
  U seeds(0ULL);
  LoopState<V, Law> st;
  ResetLoop(config, law, st);
  LoopState<double, Law> fresh;
  ResetLoop(config, law, fresh);
  int member[kLanes];
  const ReferencePoint* table[kLanes];  // the lane's sampled reference, or null
  int next = 0;
  M busy;

  // Starts the next job in lane l, or leaves the lane idle. Kept out of
  // line (ASMC_LANES_COLD), as is the end of a run below: `flatten` would
  // inline them, strings and all, into the loop, which doubled the build
  // time of each flattened file without making the step any faster.
  auto load = [&](int l) ASMC_LANES_COLD {
    if (next >= count) {
      member[l] = -1;
      table[l] = nullptr;
      busy.Set(l, false);
      return;
    }
    const LaneJob& job = jobs[next];
    member[l] = next++;
    table[l] = job.reference;
    busy.Set(l, true);
    SetLane(plant, l, job.plant);
    seeds.Set(l, job.seed);
    if (config.events) SetLane(after, l, job.after);
    SetTimingLane(timing, l, job.timing);
    for (int j = 0; j < kStateSize; ++j) st.x[j].Set(l, fresh.x[j]);
    SetLaneState<V>(st.law, l, fresh.law);
    ForEachCarried(st, fresh, [l](V& lanes, const double& v) { lanes.Set(l, v); });
    st.n.Set(l, 0.0);
    ForEachMetricField(st.metrics, fresh.metrics, [l](V& lanes, const double& v) { lanes.Set(l, v); });
  };
  // A busy lane with a sampled reference, or -1: where the lanes' clocks
  // agree, its table serves them all, and no lane evaluates the trajectory.
  int tabled = -1;
  auto pick_tabled = [&]() {
    tabled = -1;
    for (int l = 0; l < kLanes && tabled < 0; ++l)
      if (busy[l] && table[l]) tabled = l;
  };
  for (int l = 0; l < kLanes; ++l) load(l);
  pick_tabled();
  if (count > 0) {
    // Idle lanes run a harmless copy of the first plant.
    for (int l = 0; l < kLanes; ++l)
      if (member[l] < 0) {
        SetLane(plant, l, jobs[0].plant);
        if (config.events) SetLane(after, l, jobs[0].after);
      }
  }

  ReferenceT<V> ref{};  // idle lanes keep zeros
  unsigned tick = 0;
  while (AnyLane(busy)) {
    // A stop request ends the loop within 1024 steps; the caller throws.
    if ((++tick & 1023u) == 0 && config.stop != nullptr && config.stop->load(std::memory_order_relaxed)) return;
    const V t = st.n * timing.ts;
    // One reference for all lanes while their clocks agree; else one each.
    int first = 0;
    while (!busy[first]) ++first;
    // A lane's table holds Eval(n Ts): the same values, without the sines.
    auto reference = [&](int l) {
      return table[l] ? table[l][static_cast<long>(st.n[l])] : trajectory.Eval(t[l]);
    };
    if (AllLanes(!busy || t == V(t[first]))) {
      const ReferencePoint r = reference(tabled >= 0 ? tabled : first);
      for (int i = 0; i < 2; ++i) {
        ref.p[i] = V(r.p[i]);
        ref.v[i] = V(r.v[i]);
        ref.a[i] = V(r.a[i]);
      }
    } else {
      for (int l = 0; l < kLanes; ++l) {
        if (!busy[l]) continue;
        const ReferencePoint r = reference(l);
        for (int i = 0; i < 2; ++i) {
          ref.p[i].Set(l, r.p[i]);
          ref.v[i].Set(l, r.v[i]);
          ref.a[i].Set(l, r.a[i]);
        }
      }
    }
    const StepOutcome<V> out = ClosedLoopStep(config, law, plant, timing, seeds, ref, t, busy, st,
                                              static_cast<StepTrace<V>*>(nullptr), &after);
    const M stopped = out.bad_output || out.beyond || out.bad_state;
    const M done = busy && (stopped || st.n >= timing.steps);
    // The runs that ended this step: their metrics, then the next jobs.
    auto finish = [&]() ASMC_LANES_COLD {
      for (int l = 0; l < kLanes; ++l) {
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
      pick_tabled();
    };
    if (AnyLane(done)) finish();
    // Idle lanes stay at the start so they carry no NaN along.
    for (int j = 0; j < kStateSize; ++j) st.x[j] = Select(busy, st.x[j], V(fresh.x[j]));
  }
}

}  // namespace
}  // namespace asmc::batch

/// The body of each RunLanes*: the law's loop. Sanitizer builds leave
/// inlining to the compiler (ASMC_NO_FLATTEN).
#if defined(ASMC_NO_FLATTEN)
#define ASMC_LANES_FLATTEN
#else
#define ASMC_LANES_FLATTEN flatten,
#endif
#define ASMC_RUN_LANES_BODY(lanes)                                             \
  VisitLaw(law, [&](const auto& l) {                                           \
    LaneLoop<lanes>(config, l, trajectory, jobs, count, no_coriolis, results); \
  })
