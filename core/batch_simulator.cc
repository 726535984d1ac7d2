#include "core/batch_simulator.h"

#include <random>
#include <stdexcept>
#include <string>

#include "core/step_math.h"

namespace asmc {
namespace {

using V = Lanes<kBatchLanes>;
using M = LaneMask<kBatchLanes>;

WheelModel<V> PackPlants(const PlatformParams* plants, int count) {
  WheelModel<V> m;
  m.no_coriolis = true;
  for (int l = 0; l < kBatchLanes; ++l) {
    const WheelModel<double> w = MakeWheelModel(plants[l < count ? l : count - 1]);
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
    m.coulomb_width = w.coulomb_width;
    m.no_coriolis = m.no_coriolis && w.no_coriolis;
  }
  return m;
}

bool Any(const M& m) {
  std::int64_t any = 0;
  for (int l = 0; l < kBatchLanes; ++l) any |= m[l];
  return any != 0;
}

/// The lock-step loop. Compiled for AVX2 and for the x86-64 baseline; the
/// loader picks the one the CPU runs (the results are the same: no FMA).
/// `flatten` inlines the step math into each clone, so it is vectorised for
/// that clone's instruction set.
__attribute__((target_clones("avx2", "default"), flatten)) void RunLanes(
    const WheelModel<V>& plant, const SlidingModeModel& model, const ControllerConfig& cfg, bool adaptive,
    bool projected, const Trajectory& trajectory, const SimOptions& options, const MetricsSetup& setup,
    const InitialState& initial, std::mt19937_64* rngs, int count, MetricsState<V>& acc, M& diverged_mask,
    double* divergence_error, std::string* reasons) {
  const double ts = options.control_period;
  const long n_steps = options.Steps();
  const double h = ts / options.substeps;
  const double d = model.d;
  const V start[kStateSize] = {V(initial.x), V(initial.y),        V(initial.phi),     V(0.0),
                               V(0.0),       V(initial.omega[0]), V(initial.omega[1])};
  V x[kStateSize];
  for (int j = 0; j < kStateSize; ++j) x[j] = start[j];
  V mu[2];
  for (int i = 0; i < 2; ++i)
    mu[i] = adaptive ? V(projected ? Clamp(cfg.k_init[i], cfg.k_min[i], cfg.k_max[i]) : cfg.k_init[i])
                     : V(cfg.k[i]);
  V pending[2] = {V(0.0), V(0.0)};
  std::normal_distribution<double> gauss[kBatchLanes];  // one per lane: each caches its second draw
  const bool noisy = options.noise.Enabled();
  const double sigma[kStateSize] = {options.noise.position,    options.noise.position,
                                    options.noise.heading,     options.noise.wheel_angle,
                                    options.noise.wheel_angle, options.noise.wheel_speed,
                                    options.noise.wheel_speed};
  M active;
  for (int l = 0; l < kBatchLanes; ++l) {
    active.Set(l, l < count);
    diverged_mask.Set(l, false);
  }
  const V limit(options.torque_limit);
  for (long n = 0; n < n_steps; ++n) {
    if (!Any(active)) break;
    const double t = static_cast<double>(n) * ts;
    const ReferencePoint ref = trajectory.Eval(t);
    V measured[kStateSize];
    for (int j = 0; j < kStateSize; ++j) measured[j] = x[j];
    if (noisy) {
      for (int l = 0; l < count; ++l)
        for (int j = 0; j < kStateSize; ++j)
          if (sigma[j] > 0.0) measured[j].Set(l, x[j][l] + sigma[j] * gauss[l](rngs[l]));
    }
    V k[2], tau_cmd[2], e[2], s[2];
    if (adaptive) {
      ClampedGains(cfg, mu, k);
    } else {
      k[0] = V(cfg.k[0]);
      k[1] = V(cfg.k[1]);
    }
    SlidingModeTorque(model, measured, ref, k, tau_cmd, e, s);
    if (adaptive) AdaptGains(cfg, projected, s, ts, mu);
    V tau[2];
    for (int i = 0; i < 2; ++i) {
      const V cmd = options.delay ? pending[i] : tau_cmd[i];
      pending[i] = tau_cmd[i];
      tau[i] = Select(cmd > limit, limit, Select(cmd < -limit, -limit, cmd));
    }
    V e_true[2] = {e[0], e[1]};
    if (noisy) {
      V sp, cp;
      SinCos(x[kPhi], &sp, &cp);
      e_true[0] = x[kX] + d * cp - ref.p[0];
      e_true[1] = x[kY] + d * sp - ref.p[1];
    }
    // Divergence before this step's metrics, as in Simulate().
    const M finite = IsFinite(tau[0]) && IsFinite(tau[1]) && IsFinite(s[0]) && IsFinite(s[1]) &&
                     IsFinite(e_true[0]) && IsFinite(e_true[1]);
    const V en = Sqrt(e_true[0] * e_true[0] + e_true[1] * e_true[1]);
    const M beyond = en > options.divergence_bound;
    for (int l = 0; l < count; ++l) {
      if (!active[l]) continue;
      if (!finite[l]) {
        reasons[l] = "non-finite torque or error at t = " + std::to_string(t) + " s";
      } else if (beyond[l]) {
        reasons[l] = "tracking error above the divergence bound at t = " + std::to_string(t) + " s";
        divergence_error[l] = en[l];
      } else {
        continue;
      }
      active.Set(l, false);
      diverged_mask.Set(l, true);
    }
    AddMetrics(setup, acc, t, e_true, s, tau, k, active);
    for (int sub = 0; sub < options.substeps; ++sub) Rk4StepT(plant, x, tau, h);
    const M state_ok = IsFinite(x[kX]) && IsFinite(x[kY]) && IsFinite(x[kPhi]) && IsFinite(x[kTheta1]) &&
                       IsFinite(x[kTheta2]) && IsFinite(x[kOmega1]) && IsFinite(x[kOmega2]) &&
                       Abs(x[kOmega1]) <= options.speed_bound && Abs(x[kOmega2]) <= options.speed_bound;
    for (int l = 0; l < count; ++l) {
      if (!active[l] || state_ok[l]) continue;
      reasons[l] =
          "plant state non-finite or wheel speed above the bound after t = " + std::to_string(t) + " s";
      active.Set(l, false);
      diverged_mask.Set(l, true);
    }
    // Park stopped lanes at the start so they carry no NaN along.
    for (int j = 0; j < kStateSize; ++j) x[j] = Select(active, x[j], start[j]);
  }
}

}  // namespace

bool BatchCompatible(const PlatformParams* plants, int count) {
  // The exact-sign Coulomb law only: the smooth one goes through std::tanh
  // in the scalar plant (shared with identification) and Tanh in lanes.
  for (int l = 0; l < count; ++l)
    if (plants[l].coulomb_width != 0.0) return false;
  return count >= 1 && count <= kBatchLanes;
}

void SimulateBatch(const PlatformParams* plants, const std::uint64_t* noise_seeds, int count,
                   const ControllerConfig& controller, const PlatformParams& nominal,
                   const Trajectory& trajectory, const SimOptions& options, const MetricsOptions& metrics,
                   const InitialState& initial, RunMetrics* results) {
  if (count < 1 || count > kBatchLanes) throw std::invalid_argument("batch: between 1 and 8 members");
  if (!BatchCompatible(plants, count))
    throw std::invalid_argument("batch: the plants differ in their Coulomb law");
  if (std::string m = options.Validate(); !m.empty()) throw std::invalid_argument("simulation." + m);
  if (std::string m = metrics.Validate(); !m.empty()) throw std::invalid_argument("metrics." + m);
  if (std::string m = initial.Validate(); !m.empty()) throw std::invalid_argument("initial." + m);
  if (std::string m = controller.Validate(); !m.empty()) throw std::invalid_argument("controller." + m);
  if (std::string m = nominal.Validate(); !m.empty()) throw std::invalid_argument("nominal." + m);
  for (int l = 0; l < count; ++l)
    if (std::string m = plants[l].Validate(); !m.empty()) throw std::invalid_argument("plant." + m);

  const bool adaptive = controller.type != ControllerType::kSmc;
  const bool projected = controller.type == ControllerType::kAsmcProjected;
  const SlidingModeModel model = SlidingModeModel::Make(controller, nominal);
  const WheelModel<V> plant = PackPlants(plants, count);
  const long n_steps = options.Steps();
  MetricsSetup setup;
  setup.ts = options.control_period;
  setup.tail_start = static_cast<double>(n_steps) * options.control_period * (2.0 / 3.0);
  setup.convergence_tolerance = metrics.convergence_tolerance;
  setup.reaching_tolerance = metrics.reaching_tolerance;
  for (int i = 0; i < 2; ++i) {
    setup.k_min[i] = controller.k_min[i];
    setup.k_max[i] = controller.k_max[i];
  }
  MetricsState<V> acc;
  InitMetrics(acc);
  std::mt19937_64 rngs[kBatchLanes];
  for (int l = 0; l < count; ++l) rngs[l].seed(noise_seeds[l]);
  M diverged;
  double divergence_error[kBatchLanes];
  std::string reasons[kBatchLanes];
  for (int l = 0; l < kBatchLanes; ++l) divergence_error[l] = options.divergence_bound;
  RunLanes(plant, model, controller, adaptive, projected, trajectory, options, setup, initial, rngs, count,
           acc, diverged, divergence_error, reasons);

  const long requested = n_steps;
  for (int l = 0; l < count; ++l) {
    MetricsState<double> one;
    auto take = [l](const V& v) { return v[l]; };
    one.ise = take(acc.ise);
    one.iae = take(acc.iae);
    one.max_error = take(acc.max_error);
    one.tail_sq = take(acc.tail_sq);
    one.tail_n = take(acc.tail_n);
    one.tail_max = take(acc.tail_max);
    one.convergence_time = take(acc.convergence_time);
    one.converged = take(acc.converged);
    one.reached = take(acc.reached);
    one.reaching_time = take(acc.reaching_time);
    one.sum_tau_sq = take(acc.sum_tau_sq);
    one.effort = take(acc.effort);
    one.torque_peak = take(acc.torque_peak);
    one.chattering = take(acc.chattering);
    one.steps = take(acc.steps);
    for (int i = 0; i < 2; ++i) {
      one.last_tau[i] = take(acc.last_tau[i]);
      one.at_min[i] = take(acc.at_min[i]);
      one.at_max[i] = take(acc.at_max[i]);
      one.k_lowest[i] = take(acc.k_lowest[i]);
      one.k_highest[i] = take(acc.k_highest[i]);
    }
    results[l] =
        FinishMetrics(setup, one, requested, adaptive, diverged[l] != 0, reasons[l], divergence_error[l]);
  }
}

}  // namespace asmc
