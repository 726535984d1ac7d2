#include "core/simulator.h"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "core/step_math.h"

namespace asmc {

long SimOptions::Steps() const { return std::lround(duration / control_period); }

std::string SimOptions::Validate() const {
  // Builds a message only on failure: a valid run allocates nothing.
  auto fail = [](const char* key, const char* allowed, double got) {
    std::ostringstream os;
    os << key << ": " << allowed << " (got " << got << ")";
    return os.str();
  };
  if (!(std::isfinite(duration) && duration > 0.0))
    return fail("duration", "must be a finite number > 0", duration);
  if (!(std::isfinite(control_period) && control_period > 0.0))
    return fail("control_period", "must be a finite number > 0", control_period);
  if (control_period > duration)
    return fail("control_period", "must not exceed the duration", control_period);
  if (duration / control_period > 1e9)
    return fail("control_period", "gives more than 1e9 control steps", control_period);
  if (substeps < 1 || substeps > 10000)
    return fail("substeps", "must be a whole number in [1, 10000]", substeps);
  if (!(torque_limit > 0.0))
    return fail("torque_limit", "must be a number > 0, or none for no limit", torque_limit);
  if (!(std::isfinite(divergence_bound) && divergence_bound > 0.0))
    return fail("divergence_bound", "must be a finite number > 0", divergence_bound);
  if (!(std::isfinite(speed_bound) && speed_bound > 0.0))
    return fail("speed_bound", "must be a finite number > 0", speed_bound);
  const std::pair<const char*, double> noise_terms[] = {{"noise.position", noise.position},
                                                        {"noise.heading", noise.heading},
                                                        {"noise.wheel_angle", noise.wheel_angle},
                                                        {"noise.wheel_speed", noise.wheel_speed}};
  for (const auto& [key, v] : noise_terms)
    if (!(std::isfinite(v) && v >= 0.0)) return fail(key, "must be a finite standard deviation >= 0", v);
  return {};
}

std::string InitialState::Validate() const {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(phi))
    return "x, y, phi: must be finite numbers";
  if (!std::isfinite(omega[0]) || !std::isfinite(omega[1])) return "omega: must be two finite numbers";
  return {};
}

void Rk4Step(const WheelModel<double>& plant, double x[kStateSize], const double tau[2], double h) {
  Rk4StepT(plant, x, tau, h);
}

namespace {

double Saturate(double v, double limit) { return v > limit ? limit : (v < -limit ? -limit : v); }

bool AllFinite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace

RunResult Simulate(const WheelModel<double>& plant, const Controller& controller,
                   const Trajectory& trajectory, const SimOptions& options,
                   const MetricsOptions& metrics_options, const InitialState& initial,
                   std::vector<LogRow>* log) {
  if (std::string msg = options.Validate(); !msg.empty()) throw std::invalid_argument("simulation." + msg);
  if (std::string msg = metrics_options.Validate(); !msg.empty())
    throw std::invalid_argument("metrics." + msg);
  if (std::string msg = initial.Validate(); !msg.empty()) throw std::invalid_argument("initial." + msg);

  const ControllerConfig& cfg = controller.config();
  const double ts = options.control_period;
  const long n_steps = options.Steps();
  const double h = ts / options.substeps;
  const double d = controller.look_ahead();
  MetricsAccumulator acc(metrics_options, ts, static_cast<double>(n_steps) * ts, controller.AdaptsGains(),
                         cfg.k_min.data(), cfg.k_max.data());

  double x[kStateSize] = {initial.x, initial.y, initial.phi, 0.0, 0.0, initial.omega[0], initial.omega[1]};
  double measured[kStateSize];
  ControllerState cstate;
  controller.Reset(cstate);
  ControlOutput out{};
  double pending[2] = {0.0, 0.0};  // torque computed one sample earlier (delay)

  std::mt19937_64 rng(options.noise.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const bool noisy = options.noise.Enabled();
  const double sigma[kStateSize] = {options.noise.position,    options.noise.position,
                                    options.noise.heading,     options.noise.wheel_angle,
                                    options.noise.wheel_angle, options.noise.wheel_speed,
                                    options.noise.wheel_speed};

  if (log) {
    log->clear();
    log->reserve(static_cast<std::size_t>(n_steps));
  }

  bool diverged = false;
  std::string reason;
  double divergence_error = options.divergence_bound;
  for (long n = 0; n < n_steps; ++n) {
    const double t = static_cast<double>(n) * ts;
    const ReferencePoint ref = trajectory.Eval(t);
    for (int j = 0; j < kStateSize; ++j)
      measured[j] = noisy && sigma[j] > 0.0 ? x[j] + sigma[j] * gauss(rng) : x[j];
    controller.Step(measured, ref, ts, cstate, out);

    double tau[2];
    for (int i = 0; i < 2; ++i) {
      const double cmd = options.delay ? pending[i] : out.tau[i];
      pending[i] = out.tau[i];
      tau[i] = Saturate(cmd, options.torque_limit);
    }

    // Metrics score the true state at the tracked point, not the noisy reading.
    double e_true[2] = {out.e[0], out.e[1]};
    if (noisy) {
      double sp, cp;
      SinCos(x[kPhi], &sp, &cp);
      e_true[0] = x[kX] + d * cp - ref.p[0];
      e_true[1] = x[kY] + d * sp - ref.p[1];
    }

    if (!AllFinite(tau, 2) || !AllFinite(out.s, 2) || !AllFinite(e_true, 2)) {
      diverged = true;
      reason = "non-finite torque or error at t = " + std::to_string(t) + " s";
      break;
    }
    if (const double en = std::sqrt(e_true[0] * e_true[0] + e_true[1] * e_true[1]);
        en > options.divergence_bound) {
      diverged = true;
      divergence_error = en;
      reason = "tracking error above the divergence bound at t = " + std::to_string(t) + " s";
      break;
    }
    acc.Add(t, e_true, out.s, tau, out.k);
    if (log) {
      log->push_back({t, measured[0], measured[1], measured[2], measured[3], measured[4], measured[5],
                      measured[6], tau[0], tau[1], ref.p[0], ref.p[1], out.e[0], out.e[1], out.s[0], out.s[1],
                      out.k[0], out.k[1]});
    }
    for (int sub = 0; sub < options.substeps; ++sub) Rk4Step(plant, x, tau, h);
    if (!AllFinite(x, kStateSize) || std::abs(x[kOmega1]) > options.speed_bound ||
        std::abs(x[kOmega2]) > options.speed_bound) {
      diverged = true;
      reason = "plant state non-finite or wheel speed above the bound after t = " + std::to_string(t) + " s";
      break;
    }
  }

  RunResult result;
  result.metrics = acc.Finish(diverged, reason, divergence_error);
  for (int j = 0; j < kStateSize; ++j) result.final_state[j] = x[j];
  return result;
}

}  // namespace asmc
