#include "core/simulator.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/closed_loop.h"

namespace asmc {

long SimOptions::Steps() const { return std::lround(duration / control_period); }

Problem SimOptions::Validate() const {
  // Builds a message only on failure: a valid run allocates nothing.
  auto fail = [](const char* key, const char* allowed, double got) {
    std::ostringstream os;
    os << allowed << " (got " << got << ")";
    return Problem(key, os.str());
  };
  if (!(std::isfinite(duration) && duration > 0.0))
    return fail("duration", "must be a finite number > 0", duration);
  if (duration > 1e6) return fail("duration", "must be at most 1e6 s (11.6 days)", duration);
  if (!(std::isfinite(control_period) && control_period > 0.0))
    return fail("control_period", "must be a finite number > 0", control_period);
  if (control_period > duration)
    return fail("control_period", "must not exceed the duration", control_period);
  if (duration / control_period > 1e9) {
    std::ostringstream os;
    os << "gives more than 1e9 control steps over the duration of " << duration << " s (got " << control_period
       << ")";
    return Problem("control_period", os.str());
  }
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

Problem InitialState::Validate() const {
  // Bounds far beyond any run, that keep x + d cos(phi) and the wheel
  // dynamics finite: a heading of 1e308 rad is a typo, not a start.
  auto fail = [](const char* key, const char* allowed, double got) {
    std::ostringstream os;
    os << allowed << " (got " << got << ")";
    return Problem(key, os.str());
  };
  for (const auto& [key, v] : {std::pair{"x", x}, std::pair{"y", y}})
    if (!(std::isfinite(v) && std::abs(v) <= 1e6)) return fail(key, "must be a finite number in [-1e6, 1e6] m", v);
  if (!(std::isfinite(phi) && std::abs(phi) <= 1e4)) return fail("phi", "must be a finite number in [-1e4, 1e4] rad", phi);
  for (int i = 0; i < 2; ++i)
    if (!(std::isfinite(omega[i]) && std::abs(omega[i]) <= 1e4))
      return fail("omega", "must be two finite numbers in [-1e4, 1e4] rad/s", omega[i]);
  return {};
}

void Rk4Step(const WheelModel<double>& plant, double x[kStateSize], const double tau[2], double h) {
  Rk4StepT(plant, x, tau, h);
}

LoopConfig LoopConfig::Make(const SlidingModeModel& model, const LawVariant& law, const SimOptions& options,
                            const MetricsOptions& metrics, const InitialState& initial) {
  LoopConfig c;
  c.model = model;
  c.noise = NoiseTable::Make(options.noise.position, options.noise.heading, options.noise.wheel_angle,
                             options.noise.wheel_speed);
  c.delay = options.delay;
  c.torque_limit = options.torque_limit;
  c.substeps = options.substeps;
  c.divergence_bound = options.divergence_bound;
  c.speed_bound = options.speed_bound;
  VisitLaw(law, [&](const auto& l) {
    const double floor[2] = {l.GainFloor(0), l.GainFloor(1)}, ceiling[2] = {l.GainCeiling(0), l.GainCeiling(1)};
    c.metrics = MetricsSetup::Make(metrics, l.Adapts(), floor, ceiling);
  });
  c.initial = initial;
  return c;
}

std::string DivergenceReason(bool bad_output, bool beyond, double t) {
  if (bad_output) return "non-finite torque or error at t = " + std::to_string(t) + " s";
  if (beyond) return "tracking error above the divergence bound at t = " + std::to_string(t) + " s";
  return "plant state non-finite or wheel speed above the bound after t = " + std::to_string(t) + " s";
}

RunResult Simulate(const WheelModel<double>& plant, const Controller& controller,
                   const Trajectory& trajectory, const SimOptions& options,
                   const MetricsOptions& metrics_options, const InitialState& initial,
                   std::vector<LogRow>* log) {
  if (std::string msg = options.Validate(); !msg.empty()) throw std::invalid_argument("simulation." + msg);
  if (std::string msg = metrics_options.Validate(); !msg.empty())
    throw std::invalid_argument("metrics." + msg);
  if (std::string msg = initial.Validate(); !msg.empty()) throw std::invalid_argument("initial." + msg);

  const LoopConfig config =
      LoopConfig::Make(controller.model(), controller.law(), options, metrics_options, initial);
  const LoopTiming<double> timing = MakeTiming(options.control_period, options.duration, options.substeps);
  const long n_steps = static_cast<long>(timing.steps);
  if (log) {
    log->clear();
    log->reserve(static_cast<std::size_t>(n_steps));
  }
  RunResult result;
  VisitLaw(controller.law(), [&](const auto& law) {
    using L = std::remove_cvref_t<decltype(law)>;
    LoopState<double, L> st;
    ResetLoop(config, law, st);
    bool diverged = false;
    std::string reason;
    double divergence_error = options.divergence_bound;
    StepTrace<double> trace;
    for (long n = 0; n < n_steps; ++n) {
      const double t = static_cast<double>(n) * timing.ts;
      const ReferencePoint ref = trajectory.Eval(t);
      const StepOutcome<double> out = ClosedLoopStep(config, law, plant, timing, options.noise.seed, ref, t, true,
                                                     st, log ? &trace : nullptr);
      if (out.bad_output || out.beyond) {
        diverged = true;
        if (!out.bad_output) divergence_error = out.error;
        reason = DivergenceReason(out.bad_output, out.beyond, t);
        break;
      }
      if (log) {
        const auto& m = trace.measured;
        log->push_back({t, m[0], m[1], m[2], m[3], m[4], m[5], m[6], trace.tau[0], trace.tau[1], ref.p[0],
                        ref.p[1], trace.e[0], trace.e[1], trace.s[0], trace.s[1], trace.k[0], trace.k[1]});
      }
      if (out.bad_state) {
        diverged = true;
        reason = DivergenceReason(false, false, t);
        break;
      }
    }
    result.metrics =
        FinishMetrics(config.metrics, timing.clock, st.metrics, n_steps, diverged, reason, divergence_error);
    result.metrics.layer_slope = LayerSlope(config.model, law, plant, timing.ts);
    for (int j = 0; j < kStateSize; ++j) result.final_state[j] = st.x[j];
  });
  return result;
}

}  // namespace asmc
