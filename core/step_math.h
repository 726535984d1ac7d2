#pragma once
/// The arithmetic of one sampled-data step, written once as templates on
/// the value type V (double for one run, Lanes<N> for N members in
/// lock-step, core/lanes.h): the sliding-mode torque (docs/equations.md section 4,
/// paper eqs. 26-37), the Plestan gain law, RK4 on the plant, and the
/// streaming metrics. Simulate() and SimulateBatch() both run these, so a
/// member's numbers are the same whichever path evaluated it.

#include <algorithm>
#include <limits>
#include <string>

#include "core/controller.h"
#include "core/dynamics.h"
#include "core/lanes.h"
#include "core/metrics.h"
#include "core/trajectory.h"

namespace asmc {

/// sw(s): sign(s), sat(s / w), tanh(s / w), with 1 / w given.
template <typename V>
inline V SwitchingOf(Switching kind, double inv_width, const V& s) {
  switch (kind) {
    case Switching::kSign:
      return Sign(s);
    case Switching::kSat: {
      const V u = s * inv_width;
      return Select(u > 1.0, V(1.0), Select(u < -1.0, V(-1.0), u));
    }
    case Switching::kTanh:
      return Tanh(s * inv_width);
  }
  return V(0.0);
}

/// The sliding surface at one instant: e, s and u0 = -J_dot omega + y_d_ddot
/// - Lambda e_dot (eqs. 26-31), with what the torque needs of J.
template <typename V>
struct SurfacePoint {
  V e[2], s[2], u0[2];
  V j11, j12, j21, j22;
  V w0, w1, yaw;
};

/// sp, cp: the sine and cosine of x[kPhi] (the closed loop shares them
/// with the plant's RK4 step where the heading is read without noise).
template <typename V>
inline void SlidingSurface(const SlidingModeModel& p, const V x[kStateSize], const V& sp, const V& cp,
                           const ReferenceT<V>& ref, SurfacePoint<V>& o) {
  o.w0 = x[kOmega1];
  o.w1 = x[kOmega2];
  const double hr = 0.5 * p.r;
  const double cd = p.c * p.d;
  o.j11 = hr * cp - cd * sp, o.j12 = hr * cp + cd * sp;
  o.j21 = hr * sp + cd * cp, o.j22 = hr * sp - cd * cp;
  o.yaw = p.c * (o.w0 - o.w1);
  const V sum = o.w0 + o.w1;
  const V jdw[2] = {-hr * sp * o.yaw * sum - p.d * cp * o.yaw * o.yaw,
                    hr * cp * o.yaw * sum - p.d * sp * o.yaw * o.yaw};
  const V y[2] = {x[kX] + p.d * cp, x[kY] + p.d * sp};
  const V jw[2] = {o.j11 * o.w0 + o.j12 * o.w1, o.j21 * o.w0 + o.j22 * o.w1};
  for (int i = 0; i < 2; ++i) {
    const V ei = y[i] - ref.p[i];
    const V e_dot = jw[i] - ref.v[i];
    o.e[i] = ei;
    o.s[i] = e_dot + p.lambda[i] * ei;
    o.u0[i] = -jdw[i] + ref.a[i] - p.lambda[i] * e_dot;
  }
}

/// tau = H0 J^-1 (u0 + us) + C0 + tau_f_hat (eq. 29, with us of eq. 35).
template <typename V>
[[gnu::always_inline]] inline void FeedbackTorque(const SlidingModeModel& p, const SurfacePoint<V>& o, const V us[2], V tau[2]) {
  const V u[2] = {o.u0[0] + us[0], o.u0[1] + us[1]};
  const V inv_det = 1.0 / (o.j11 * o.j22 - o.j12 * o.j21);
  const V a0 = (o.j22 * u[0] - o.j12 * u[1]) * inv_det;
  const V a1 = (-o.j21 * u[0] + o.j11 * u[1]) * inv_det;
  tau[0] = p.nominal.h11 * a0 + p.nominal.h12 * a1;
  tau[1] = p.nominal.h12 * a0 + p.nominal.h11 * a1;
  if (p.nominal.mca != 0.0) {
    const V v = p.r * (o.w0 + o.w1) * 0.5;
    const V kk = p.nominal.mca * o.yaw;
    tau[0] = tau[0] + kk * (p.c * v - p.r * 0.5 * o.yaw);
    tau[1] = tau[1] + kk * (-p.c * v - p.r * 0.5 * o.yaw);
  }
  if (p.compensate) {
    const V w[2] = {o.w0, o.w1};
    for (int i = 0; i < 2; ++i) {
      // The nominal model's own friction law (core/friction.h), on V.
      const V level = VisitFriction(p.nominal.friction, [&](const auto& f) {
        return f.template As<V>().Level(i, V(p.nominal.fs[i]), w[i]);
      });
      tau[i] = tau[i] + (p.nominal.fv[i] * w[i] + level + p.nominal.offset[i]);
    }
  }
}

/// One controller step of any law: its gain, the surface, its switching
/// term, the torque, then its state advanced by Ts. sp, cp: the sine and
/// cosine of x[kPhi].
template <typename V, typename Law, typename T>
inline void LawStep(const SlidingModeModel& p, const Law& law, typename Law::template State<V>& st,
                    const V x[kStateSize], const V& sp, const V& cp, const ReferenceT<V>& ref, const T& ts,
                    V tau[2], V e[2], V s[2], V k[2]) {
  law.Gain(st, k);
  SurfacePoint<V> o;
  SlidingSurface(p, x, sp, cp, ref, o);
  const V sw[2] = {SwitchingOf(p.switching, p.inv_width, o.s[0]), SwitchingOf(p.switching, p.inv_width, o.s[1])};
  V us[2];
  law.Term(st, k, o.s, sw, us);
  FeedbackTorque(p, o, us, tau);
  law.Advance(st, o.s, sw, ts);
  for (int i = 0; i < 2; ++i) {
    e[i] = o.e[i];
    s[i] = o.s[i];
  }
}

/// One RK4 step of length h with the torque held, from s0, c0, the sine
/// and cosine of x[kPhi]: the stages' headings are rotated from them
/// (RotateHeading), and the friction model is picked from its variant once
/// for the four stages.
template <typename V, typename H>
inline void Rk4StepFrom(const WheelModel<V>& plant, V x[kStateSize], const V& s0, const V& c0, const V tau[2],
                        const H& h) {
  VisitFriction(plant.friction, [&](const auto& model) {
    V k1[kStateSize], k2[kStateSize], k3[kStateSize], k4[kStateSize], tmp[kStateSize];
    const V phi = x[kPhi];
    V c, s;
    PlatformRhsWithHeading(plant, model, x, c0, s0, tau, k1);
    for (int j = 0; j < kStateSize; ++j) tmp[j] = x[j] + 0.5 * h * k1[j];
    RotateHeading(c0, s0, phi, tmp[kPhi] - phi, &c, &s);
    PlatformRhsWithHeading(plant, model, tmp, c, s, tau, k2);
    for (int j = 0; j < kStateSize; ++j) tmp[j] = x[j] + 0.5 * h * k2[j];
    RotateHeading(c0, s0, phi, tmp[kPhi] - phi, &c, &s);
    PlatformRhsWithHeading(plant, model, tmp, c, s, tau, k3);
    for (int j = 0; j < kStateSize; ++j) tmp[j] = x[j] + h * k3[j];
    RotateHeading(c0, s0, phi, tmp[kPhi] - phi, &c, &s);
    PlatformRhsWithHeading(plant, model, tmp, c, s, tau, k4);
    for (int j = 0; j < kStateSize; ++j) x[j] = x[j] + h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
  });
}

/// One RK4 step of length h with the torque held: one sine and cosine.
template <typename V, typename H>
inline void Rk4StepT(const WheelModel<V>& plant, V x[kStateSize], const V tau[2], const H& h) {
  V s0, c0;
  SinCos(x[kPhi], &s0, &c0);
  Rk4StepFrom(plant, x, s0, c0, tau, h);
}

template <typename V>
inline void InitMetrics(MetricsState<V>& m) {
  m = MetricsState<V>{};
  for (int i = 0; i < 2; ++i) {
    m.k_lowest[i] = V(std::numeric_limits<double>::infinity());
    m.k_highest[i] = V(-std::numeric_limits<double>::infinity());
  }
}

/// Adds one control step at time t where `active` holds (docs/metrics.md).
template <typename V, typename M>
inline void AddMetrics(const MetricsSetup& p, const MetricsClock<V>& clock, MetricsState<V>& m, const V& t,
                       const V e[2], const V s[2], const V tau[2], const V k[2], const M& active) {
  auto upd = [&](V& field, const V& value) { field = Select(active, value, field); };
  const V e2 = e[0] * e[0] + e[1] * e[1];
  const V en = Sqrt(e2);
  upd(m.ise, m.ise + e2 * clock.ts);
  upd(m.iae, m.iae + en * clock.ts);
  upd(m.max_error, Max(m.max_error, en));
  const auto tail = active && t >= clock.tail_start;
  const auto tail_first = tail && m.tail_n < 0.5;
  m.tail_sq = Select(tail, m.tail_sq + e2, m.tail_sq);
  m.tail_n = Select(tail, m.tail_n + 1.0, m.tail_n);
  m.tail_max = Select(tail, Max(m.tail_max, en), m.tail_max);
  upd(m.convergence_time, Select(en > p.convergence_tolerance, t + clock.ts, m.convergence_time));
  const auto enters = m.reached < 0.5 && Max(Abs(s[0]), Abs(s[1])) <= p.reaching_tolerance;
  upd(m.reaching_time, Select(enters, t, m.reaching_time));
  upd(m.reached, Select(enters, V(1.0), m.reached));
  const V tau2 = tau[0] * tau[0] + tau[1] * tau[1];
  upd(m.sum_tau_sq, m.sum_tau_sq + tau2);
  upd(m.effort, m.effort + tau2 * clock.ts);
  const V peak = Max(Abs(tau[0]), Abs(tau[1]));
  upd(m.torque_peak_time, Select(m.torque_peak < peak, t, m.torque_peak_time));
  upd(m.torque_peak, Max(m.torque_peak, peak));
  upd(m.chattering,
      Select(m.steps > 0.5, m.chattering + (Abs(tau[0] - m.last_tau[0]) + Abs(tau[1] - m.last_tau[1])),
             m.chattering));
  for (int i = 0; i < 2; ++i) {
    upd(m.last_tau[i], tau[i]);
    upd(m.tau_peak[i], Max(m.tau_peak[i], Abs(tau[i])));
    upd(m.at_min[i], Select(k[i] <= p.k_min[i], m.at_min[i] + 1.0, m.at_min[i]));
    upd(m.at_max[i], Select(k[i] >= p.k_max[i], m.at_max[i] + 1.0, m.at_max[i]));
    upd(m.k_lowest[i], Min(m.k_lowest[i], k[i]));
    upd(m.k_highest[i], Max(m.k_highest[i], k[i]));
    m.k_tail[i] = Select(tail_first, k[i], m.k_tail[i]);
    upd(m.k_last[i], k[i]);
  }
  upd(m.steps, m.steps + 1.0);
  upd(m.converged, Select(en <= p.convergence_tolerance, V(1.0), V(0.0)));
}

/// The largest eigenvalue of H^-1 H0, nominal over true inertia: H and H0
/// share their eigenvectors (1, 1) and (1, -1), so it is the larger ratio of
/// h11 + h12 and of h11 - h12.
double InertiaRatio(const WheelModel<double>& nominal, const WheelModel<double>& plant);

/// The discrete-time boundary-layer slope of RunMetrics::layer_slope for
/// a law, its nominal model, a plant and a control period.
template <typename Law>
double LayerSlope(const SlidingModeModel& model, const Law& law, const WheelModel<double>& plant,
                  double control_period) {
  if (model.switching == Switching::kSign) return std::numeric_limits<double>::infinity();
  return std::max(law.LayerGain(0, model.width), law.LayerGain(1, model.width)) * control_period *
         InertiaRatio(model.nominal, plant) * model.inv_width;
}

/// RunMetrics of one run's sums (docs/metrics.md).
RunMetrics FinishMetrics(const MetricsSetup& p, const MetricsClock<double>& clock,
                         const MetricsState<double>& m, long requested_steps, bool diverged,
                         const std::string& reason, double divergence_error);

}  // namespace asmc
