#pragma once
/// One control period of the sampled-data closed loop (docs/equations.md section 4),
/// written once on the value type V: double for one run (Simulate), Lanes<N>
/// for N ensemble members in lock-step (SimulateMembers). It covers the
/// measurement noise, the control law and its gain adaptation, the one-sample
/// delay, the torque limit, the true-state tracking error, the divergence
/// checks, the metrics and the RK4 substeps, so every member's numbers are
/// the same whichever path ran it.

#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>

#include "core/controller.h"
#include "core/noise.h"
#include "core/simulator.h"
#include "core/step_math.h"

namespace asmc {

/// The lane-mask type of V (bool for double).
template <typename V>
using MaskOf = decltype(V() < V());

/// What every lane of a run shares: the surface, the loop's options and
/// the metric setup (the law itself is a type of the loop).
struct LoopConfig {
  SlidingModeModel model;
  NoiseTable noise;
  bool delay = false;
  double torque_limit = 0.0;
  int substeps = 1;
  double divergence_bound = 10.0, speed_bound = 1e4;
  MetricsSetup metrics;
  InitialState initial;

  static LoopConfig Make(const SlidingModeModel& model, const LawVariant& law, const SimOptions& options,
                         const MetricsOptions& metrics, const InitialState& initial);
};

/// The time base of one run: control period, RK4 step, requested steps,
/// tail window (one value per lane for lanes).
template <typename V>
struct LoopTiming {
  V ts{1e-3};
  V h{1e-3};
  V steps{0.0};  ///< a whole number
  MetricsClock<V> clock;
};

/// The time base of a run of `control_period` with the loop's substeps.
inline LoopTiming<double> MakeTiming(double control_period, double duration, int substeps) {
  LoopTiming<double> t;
  t.ts = control_period;
  t.h = control_period / substeps;
  const long steps = std::lround(duration / control_period);
  t.steps = static_cast<double>(steps);
  t.clock.ts = control_period;
  t.clock.tail_start = static_cast<double>(steps) * control_period * (2.0 / 3.0);
  return t;
}

/// What a run carries from one control period to the next.
template <typename V, typename Law>
struct LoopState {
  V x[kStateSize];
  typename Law::template State<V> law;
  V pending[2];  ///< torque computed one sample earlier (delay) [N m]
  V n{0.0};      ///< control steps taken
  MetricsState<V> metrics;
};

/// The state a run starts from.
template <typename V, typename Law>
inline void ResetLoop(const LoopConfig& c, const Law& law, LoopState<V, Law>& st) {
  const double start[kStateSize] = {c.initial.x, c.initial.y,        c.initial.phi,     0.0,
                                    0.0,         c.initial.omega[0], c.initial.omega[1]};
  for (int j = 0; j < kStateSize; ++j) st.x[j] = V(start[j]);
  law.Reset(st.law);
  for (int i = 0; i < 2; ++i) st.pending[i] = V(0.0);
  st.n = V(0.0);
  InitMetrics(st.metrics);
}

/// What one step showed (the run log's columns).
template <typename V>
struct StepTrace {
  V measured[kStateSize];
  V tau[2];  ///< applied over [t, t+Ts) [N m]
  V e[2];    ///< measured tracking error [m]
  V s[2];    ///< sliding variable [m/s]
  V k[2];    ///< switching gain [m/s^2]
};

/// How one step ended, per lane.
template <typename V>
struct StepOutcome {
  MaskOf<V> bad_output;  ///< torque, s or error not finite: diverged before this step's metrics
  MaskOf<V> beyond;      ///< |e| above the divergence bound: diverged before this step's metrics
  V error;               ///< |e| of the true state at the tracked point [m]
  MaskOf<V> bad_state;   ///< plant state not finite, or a wheel speed above the bound, after the RK4
};

/// One control period at t = n Ts for the lanes where `active` holds: the
/// controller reads the (noisy) state, its torque is held (delayed and
/// limited) while the plant is integrated; metrics score the true state.
/// Lanes that diverge before the metrics keep their state (the caller stops
/// them); `trace`, when given, receives what the run log shows.
template <typename V, typename M, typename Law>
inline StepOutcome<V> ClosedLoopStep(const LoopConfig& c, const Law& law, const WheelModel<V>& plant,
                                     const LoopTiming<V>& timing, const BitsOf<V>& noise_seed,
                                     const ReferenceT<V>& ref, const V& t, const M& active, LoopState<V, Law>& st,
                                     StepTrace<V>* trace = nullptr) {
  // One sine and cosine of the true heading serves the controller where it
  // reads the heading without noise, the true tracking error and the first
  // RK4 stage: the same bits as three calls, in one.
  V sp, cp;
  SinCos(st.x[kPhi], &sp, &cp);
  V measured[kStateSize];
  MeasureWithNoise(c.noise, noise_seed, st.n, st.x, measured);
  V k[2], tau_cmd[2], e[2], s[2];
  V msp = sp, mcp = cp;
  if (!c.noise.HeadingExact()) SinCos(measured[kPhi], &msp, &mcp);
  LawStep(c.model, law, st.law, measured, msp, mcp, ref, timing.ts, tau_cmd, e, s, k);
  V tau[2];
  const V limit(c.torque_limit);
  for (int i = 0; i < 2; ++i) {
    const V cmd = c.delay ? st.pending[i] : tau_cmd[i];
    st.pending[i] = tau_cmd[i];
    tau[i] = Select(cmd > limit, limit, Select(cmd < -limit, -limit, cmd));
  }
  // Metrics score the true state at the tracked point, not the noisy reading.
  V e_true[2] = {e[0], e[1]};
  if (c.noise.any) {
    e_true[0] = st.x[kX] + c.model.d * cp - ref.p[0];
    e_true[1] = st.x[kY] + c.model.d * sp - ref.p[1];
  }
  StepOutcome<V> out;
  out.bad_output = !(IsFinite(tau[0]) && IsFinite(tau[1]) && IsFinite(s[0]) && IsFinite(s[1]) &&
                     IsFinite(e_true[0]) && IsFinite(e_true[1]));
  out.error = Sqrt(e_true[0] * e_true[0] + e_true[1] * e_true[1]);
  out.beyond = out.error > c.divergence_bound;
  const auto ok = active && !out.bad_output && !out.beyond;
  out.bad_state = ok && !ok;
  if (trace) {
    for (int j = 0; j < kStateSize; ++j) trace->measured[j] = measured[j];
    for (int i = 0; i < 2; ++i) {
      trace->tau[i] = tau[i];
      trace->e[i] = e[i];
      trace->s[i] = s[i];
      trace->k[i] = k[i];
    }
  }
  if (!AnyLane(ok)) return out;
  AddMetrics(c.metrics, timing.clock, st.metrics, t, e_true, s, tau, k, ok);
  for (int sub = 0; sub < c.substeps; ++sub) {
    // One call site, so that the compiler inlines the RK4 step as before.
    V s0 = sp, c0 = cp;
    if (sub > 0) SinCos(st.x[kPhi], &s0, &c0);
    Rk4StepFrom(plant, st.x, s0, c0, tau, timing.h);
  }
  const auto state_ok = IsFinite(st.x[kX]) && IsFinite(st.x[kY]) && IsFinite(st.x[kPhi]) &&
                        IsFinite(st.x[kTheta1]) && IsFinite(st.x[kTheta2]) && IsFinite(st.x[kOmega1]) &&
                        IsFinite(st.x[kOmega2]) && Abs(st.x[kOmega1]) <= c.speed_bound &&
                        Abs(st.x[kOmega2]) <= c.speed_bound;
  out.bad_state = ok && !state_ok;
  st.n = Select(ok, st.n + 1.0, st.n);
  return out;
}

/// The reasons a run reports when it diverges (the same on both paths).
std::string DivergenceReason(bool bad_output, bool beyond, double t);

}  // namespace asmc
