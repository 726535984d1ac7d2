#pragma once
/// One control period of the sampled-data closed loop (docs/equations.md section 4),
/// written once on the value type V: double for one run (Simulate), Lanes<N>
/// for N ensemble members in lock-step (SimulateMembers). It covers the
/// measurement noise, the control law and its gain adaptation, the one-sample
/// delay, the torque limit, the true-state tracking error, the divergence
/// checks, the metrics and the RK4 substeps, so every member's numbers are
/// the same whichever path ran it.

#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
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
  int delay = 0;  ///< samples between a command and its application
  bool encoder = false;        ///< wheel angles and speeds read through encoders
  double tick = 0.0;           ///< one encoder tick [rad]
  double speed_filter = 0.0;   ///< the speed estimate's bandwidth [Hz]; 0 = the raw difference
  double lag = 0.0;            ///< the drive's time constant [s]; 0 = ideal
  double rate_limit = 0.0;     ///< the drive's torque rate limit [N m/s]; infinite = none
  bool events = false;         ///< the plant changes during the run
  double torque_limit = 0.0;
  int substeps = 1;
  double divergence_bound = 10.0, speed_bound = 1e4;
  MetricsSetup metrics;
  InitialState initial;
  /// The lock-step lanes end within 1024 steps once it is set (null: never).
  const std::atomic<bool>* stop = nullptr;
  /// The controller's pose is dead-reckoned from the wheel angles it reads
  /// (SimOptions::pose), with the nominal model's r and c.
  bool odometry = false;

  static LoopConfig Make(const SlidingModeModel& model, const LawVariant& law, const SimOptions& options,
                         const MetricsOptions& metrics, const InitialState& initial);
  /// The options' sensors, drive and events alone (a plant without a
  /// controller of its own, such as the HIL plant server).
  void SetPlantSide(const SimOptions& options);
};

/// The time base of one run: control period, RK4 step, requested steps,
/// tail window (one value per lane for lanes).
template <typename V>
struct LoopTiming {
  V ts{1e-3};
  V h{1e-3};
  V steps{0.0};  ///< a whole number
  MetricsClock<V> clock;
  V filter_gain{1.0};  ///< 1 - exp(-2 pi f Ts) of the speed estimate's filter
  V lag_gain{1.0};     ///< 1 - exp(-Ts / T) of the drive's lag
  V rate_step{0.0};    ///< the largest torque change in one period [N m]
  V load_time{0.0}, terrain_time{0.0};  ///< when the plant changes [s]
};

/// Writes one run's time base into lane l of the lanes' one.
template <typename V>
inline void SetTimingLane(LoopTiming<V>& lanes, int l, const LoopTiming<double>& one) {
  lanes.ts.Set(l, one.ts);
  lanes.h.Set(l, one.h);
  lanes.steps.Set(l, one.steps);
  lanes.clock.ts.Set(l, one.clock.ts);
  lanes.clock.tail_start.Set(l, one.clock.tail_start);
  lanes.filter_gain.Set(l, one.filter_gain);
  lanes.lag_gain.Set(l, one.lag_gain);
  lanes.rate_step.Set(l, one.rate_step);
  lanes.load_time.Set(l, one.load_time);
  lanes.terrain_time.Set(l, one.terrain_time);
}

/// The time base of a run of `control_period` with the loop's substeps.
inline LoopTiming<double> MakeTiming(double control_period, double duration, int substeps) {
  LoopTiming<double> t;
  t.ts = control_period;
  t.h = control_period / substeps;
  const long steps = std::lround(duration / control_period);
  t.steps = static_cast<double>(steps);
  t.clock.ts = control_period;
  t.clock.tail_start = static_cast<double>(steps) * control_period * (2.0 / 3.0);
  t.rate_step = std::numeric_limits<double>::infinity();
  t.load_time = t.terrain_time = std::numeric_limits<double>::infinity();
  return t;
}

/// The same, with the gains of the loop's filters at this period and the
/// times of the run's events.
inline LoopTiming<double> MakeTiming(const LoopConfig& c, double control_period, double duration, int substeps,
                                     const PlantEvents& events) {
  LoopTiming<double> t = MakeTiming(control_period, duration, substeps);
  if (c.speed_filter > 0.0) t.filter_gain = -std::expm1(-2.0 * 3.14159265358979323846 * c.speed_filter * control_period);
  if (c.lag > 0.0) t.lag_gain = -std::expm1(-control_period / c.lag);
  t.rate_step = c.rate_limit * control_period;
  if (c.events) {
    t.load_time = events.load_time;
    t.terrain_time = events.terrain_time;
  }
  return t;
}

/// What a run carries from one control period to the next.
template <typename V, typename Law>
struct LoopState {
  V x[kStateSize];
  typename Law::template State<V> law;
  V pending[kMaxDelay][2];  ///< commands of the last `delay` samples, newest first [N m]
  V ticks[2];               ///< encoder count at the last sample [-]
  V speed[2];               ///< encoder speed estimate [rad/s]
  V slew[2];                ///< the rate-limited command of the last sample [N m]
  V drive[2];               ///< the drive's lagged torque [N m]
  V n{0.0};      ///< control steps taken
  V odo[3];         ///< odometry: the pose x, y, phi the controller reads [m, m, rad]
  V odo_angle[2];   ///< odometry: the wheel angles of the last reading [rad]
  MetricsState<V> metrics;
};

/// Calls f(lanes, value) for every value of the loop's own carried state
/// (not the plant, the law or the metrics) of a lane state and a run's.
template <typename V, typename Law, typename F>
inline void ForEachCarried(LoopState<V, Law>& lanes, const LoopState<double, Law>& one, F&& f) {
  for (int k = 0; k < kMaxDelay; ++k)
    for (int i = 0; i < 2; ++i) f(lanes.pending[k][i], one.pending[k][i]);
  for (int i = 0; i < 2; ++i) {
    f(lanes.ticks[i], one.ticks[i]);
    f(lanes.speed[i], one.speed[i]);
    f(lanes.slew[i], one.slew[i]);
    f(lanes.drive[i], one.drive[i]);
    f(lanes.odo_angle[i], one.odo_angle[i]);
  }
  for (int j = 0; j < 3; ++j) f(lanes.odo[j], one.odo[j]);
}

/// floor(x) for |x| < 2^51, on doubles or lanes.
template <typename V>
inline V FloorWhole(const V& x) {
  const V r = RoundNearest(x);
  return Select(r > x, r - 1.0, r);
}

/// The state a run starts from.
template <typename V, typename Law>
inline void ResetLoop(const LoopConfig& c, const Law& law, LoopState<V, Law>& st) {
  const double start[kStateSize] = {c.initial.x, c.initial.y,        c.initial.phi,     0.0,
                                    0.0,         c.initial.omega[0], c.initial.omega[1]};
  for (int j = 0; j < kStateSize; ++j) st.x[j] = V(start[j]);
  law.Reset(st.law);
  for (int k = 0; k < kMaxDelay; ++k)
    for (int i = 0; i < 2; ++i) st.pending[k][i] = V(0.0);
  for (int i = 0; i < 2; ++i) {
    st.ticks[i] = V(0.0);  // the wheel angles start at 0
    st.speed[i] = V(c.initial.omega[i]);
    st.slew[i] = V(0.0);
    st.drive[i] = V(0.0);
    st.odo_angle[i] = V(0.0);
  }
  st.odo[0] = V(c.initial.x), st.odo[1] = V(c.initial.y), st.odo[2] = V(c.initial.phi);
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
  V e_true[2];  ///< the true tracking error at Pc (the metrics' error) [m]
  V drift;      ///< |odometry position - true position| at P0 [m] (0 without odometry)
};

/// How one step ended, per lane.
template <typename V>
struct StepOutcome {
  MaskOf<V> bad_output;  ///< torque, s or error not finite: diverged before this step's metrics
  MaskOf<V> beyond;      ///< |e| above the divergence bound: diverged before this step's metrics
  V error;               ///< |e| of the true state at the tracked point [m]
  MaskOf<V> bad_state;   ///< plant state not finite, or a wheel speed above the bound, after the RK4
};

/// The wheels as the encoders read them: the angle as whole ticks, the
/// speed as the backward difference of the counts over Ts through a
/// first-order filter (docs/model.md, "Encoders"). Measurement noise on the
/// speed, if any, is added to the estimate.
template <typename V, typename Law>
inline void ReadEncoders(const LoopConfig& c, const LoopTiming<V>& timing, LoopState<V, Law>& st,
                         V measured[kStateSize]) {
  const int angle[2] = {kTheta1, kTheta2}, rate[2] = {kOmega1, kOmega2};
  const auto first = st.n == 0.0;  // no earlier count: the estimate keeps its start
  for (int i = 0; i < 2; ++i) {
    const V count = FloorWhole(st.x[angle[i]] * (1.0 / c.tick));
    const V raw = (count - st.ticks[i]) * c.tick / timing.ts;
    st.speed[i] = Select(first, st.speed[i], st.speed[i] + timing.filter_gain * (raw - st.speed[i]));
    st.ticks[i] = count;
    measured[rate[i]] = st.speed[i] + (measured[rate[i]] - st.x[rate[i]]);
    measured[angle[i]] = count * c.tick;
  }
}

/// Dead reckoning (SimOptions::pose = odometry): the pose advanced by the
/// wheel angles read since the last step, with the nominal r and c and the
/// heading at the middle of the step; the reading's pose is replaced by it.
template <typename V, typename Law>
inline void Odometry(const LoopConfig& c, LoopState<V, Law>& st, V measured[kStateSize]) {
  const V d1 = measured[kTheta1] - st.odo_angle[0], d2 = measured[kTheta2] - st.odo_angle[1];
  st.odo_angle[0] = measured[kTheta1];
  st.odo_angle[1] = measured[kTheta2];
  const V ds = (0.5 * c.model.r) * (d1 + d2), dphi = c.model.c * (d1 - d2);
  V sm, cm;
  SinCos(st.odo[2] + 0.5 * dphi, &sm, &cm);
  st.odo[0] = st.odo[0] + ds * cm;
  st.odo[1] = st.odo[1] + ds * sm;
  st.odo[2] = st.odo[2] + dphi;
  measured[kX] = st.odo[0];
  measured[kY] = st.odo[1];
  measured[kPhi] = st.odo[2];
}

/// The torque the wheels receive this period: the command of `delay`
/// samples ago, limited to the torque limit, then to the drive's rate,
/// then through its first-order lag (docs/model.md, "Actuator").
template <typename V, typename Law>
inline void DriveTorque(const LoopConfig& c, const LoopTiming<V>& timing, const V tau_cmd[2], LoopState<V, Law>& st,
                        V tau[2]) {
  const V limit(c.torque_limit);
  for (int i = 0; i < 2; ++i) {
    V cmd = tau_cmd[i];
    if (c.delay > 0) {
      cmd = st.pending[c.delay - 1][i];
      for (int k = c.delay - 1; k > 0; --k) st.pending[k][i] = st.pending[k - 1][i];
      st.pending[0][i] = tau_cmd[i];
    }
    tau[i] = Select(cmd > limit, limit, Select(cmd < -limit, -limit, cmd));
  }
  if (c.rate_limit < std::numeric_limits<double>::infinity()) {
    for (int i = 0; i < 2; ++i) {
      const V step = tau[i] - st.slew[i];
      tau[i] = st.slew[i] + Select(step > timing.rate_step, timing.rate_step,
                                   Select(step < -timing.rate_step, -timing.rate_step, step));
      st.slew[i] = tau[i];
    }
  }
  if (c.lag > 0.0) {
    for (int i = 0; i < 2; ++i) {
      st.drive[i] = st.drive[i] + timing.lag_gain * (tau[i] - st.drive[i]);
      tau[i] = st.drive[i];
    }
  }
}

/// The plant at time t: its mass and inertia after the load change, its
/// friction after the terrain change, per lane.
template <typename V>
inline WheelModel<V> PlantAt(const WheelModel<V>& before, const WheelModel<V>& after, const LoopTiming<V>& timing,
                             const V& t) {
  WheelModel<V> m = before;
  const auto loaded = t >= timing.load_time;
  m.h11 = Select(loaded, after.h11, before.h11);
  m.h12 = Select(loaded, after.h12, before.h12);
  m.inv11 = Select(loaded, after.inv11, before.inv11);
  m.inv12 = Select(loaded, after.inv12, before.inv12);
  m.mca = Select(loaded, after.mca, before.mca);
  const auto changed = t >= timing.terrain_time;
  for (int i = 0; i < 2; ++i) {
    m.fv[i] = Select(changed, after.fv[i], before.fv[i]);
    m.fs[i] = Select(changed, after.fs[i], before.fs[i]);
  }
  return m;
}

/// One control period at t = n Ts for the lanes where `active` holds: the
/// controller reads the (noisy) state, its torque is held (delayed and
/// limited) while `integrate(tau, sp, cp, t)` advances the plant's state
/// st.x over the period (sp, cp: the sine and cosine of the true heading);
/// metrics score the true state. Lanes that diverge before the metrics
/// keep their state (the caller stops them); `trace`, when given, receives
/// what the run log shows. ClosedLoopStep integrates the reduced model; the
/// MuJoCo engine (contact/engine.cc) its own.
template <typename V, typename M, typename Law, typename Integrate>
inline StepOutcome<V> ClosedLoopStepWith(const LoopConfig& c, const Law& law, const LoopTiming<V>& timing,
                                         const BitsOf<V>& noise_seed, const ReferenceT<V>& ref, const V& t,
                                         const M& active, LoopState<V, Law>& st, StepTrace<V>* trace,
                                         Integrate&& integrate) {
  // One sine and cosine of the true heading serves the controller where it
  // reads the heading without noise, the true tracking error and the first
  // RK4 stage: the same bits as three calls, in one.
  V sp, cp;
  SinCos(st.x[kPhi], &sp, &cp);
  V measured[kStateSize];
  MeasureWithNoise(c.noise, noise_seed, st.n, st.x, measured);
  if (c.encoder) ReadEncoders(c, timing, st, measured);
  if (c.odometry) Odometry(c, st, measured);
  V k[2], tau_cmd[2], e[2], s[2];
  V msp = sp, mcp = cp;
  if (!c.noise.HeadingExact() || c.odometry) SinCos(measured[kPhi], &msp, &mcp);
  LawStep(c.model, law, st.law, measured, msp, mcp, ref, timing.ts, tau_cmd, e, s, k);
  V tau[2];
  DriveTorque(c, timing, tau_cmd, st, tau);
  // Metrics score the true state at the tracked point, not the noisy reading.
  V e_true[2] = {e[0], e[1]};
  if (c.noise.any || c.odometry) {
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
  V drift(0.0);
  if (c.odometry) {
    const V dx = st.odo[0] - st.x[kX], dy = st.odo[1] - st.x[kY];
    drift = Sqrt(dx * dx + dy * dy);
    st.metrics.odometry_drift = Select(ok, Max(st.metrics.odometry_drift, drift), st.metrics.odometry_drift);
  }
  if (trace) {
    for (int j = 0; j < kStateSize; ++j) trace->measured[j] = measured[j];
    for (int i = 0; i < 2; ++i) {
      trace->tau[i] = tau[i];
      trace->e[i] = e[i];
      trace->s[i] = s[i];
      trace->k[i] = k[i];
      trace->e_true[i] = e_true[i];
    }
    trace->drift = drift;
  }
  if (!AnyLane(ok)) return out;
  AddMetrics(c.metrics, timing.clock, st.metrics, t, e_true, s, tau, k, ok);
  integrate(tau, sp, cp, t);
  const auto state_ok = IsFinite(st.x[kX]) && IsFinite(st.x[kY]) && IsFinite(st.x[kPhi]) &&
                        IsFinite(st.x[kTheta1]) && IsFinite(st.x[kTheta2]) && IsFinite(st.x[kOmega1]) &&
                        IsFinite(st.x[kOmega2]) && Abs(st.x[kOmega1]) <= c.speed_bound &&
                        Abs(st.x[kOmega2]) <= c.speed_bound;
  out.bad_state = ok && !state_ok;
  st.n = Select(ok, st.n + 1.0, st.n);
  return out;
}

/// ClosedLoopStep on the reduced model: RK4 in the loop's substeps, the
/// plant after the events once they happen.
template <typename V, typename M, typename Law>
inline StepOutcome<V> ClosedLoopStep(const LoopConfig& c, const Law& law, const WheelModel<V>& plant,
                                     const LoopTiming<V>& timing, const BitsOf<V>& noise_seed,
                                     const ReferenceT<V>& ref, const V& t, const M& active, LoopState<V, Law>& st,
                                     StepTrace<V>* trace = nullptr, const WheelModel<V>* after = nullptr) {
  return ClosedLoopStepWith(c, law, timing, noise_seed, ref, t, active, st, trace,
                            [&](const V tau[2], const V& sp, const V& cp, const V& time) {
                              auto integrate = [&](const WheelModel<V>& now) {
                                for (int sub = 0; sub < c.substeps; ++sub) {
                                  // One call site, so that the compiler inlines the RK4 step as before.
                                  V s0 = sp, c0 = cp;
                                  if (sub > 0) SinCos(st.x[kPhi], &s0, &c0);
                                  Rk4StepFrom(now, st.x, s0, c0, tau, timing.h);
                                }
                              };
                              if (c.events)
                                integrate(PlantAt(plant, *after, timing, time));
                              else
                                integrate(plant);
                            });
}

/// The reasons a run reports when it diverges (the same on both paths).
std::string DivergenceReason(bool bad_output, bool beyond, double t);

}  // namespace asmc
