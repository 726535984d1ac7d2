#include "core/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "core/closed_loop.h"
#include "core/plant_engine.h"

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
  if (delay < 0 || delay > kMaxDelay) return fail("delay", "must be a whole number of samples in [0, 32], or true/false", delay);
  if (encoder.ticks < 0 || encoder.ticks > 100000000)
    return fail("encoder.ticks", "must be a whole number of ticks per revolution in [0, 1e8] (0: an ideal speed sensor)",
                encoder.ticks);
  if (!(std::isfinite(encoder.bandwidth) && encoder.bandwidth >= 0.0))
    return fail("encoder.bandwidth", "must be a finite number >= 0 Hz (0: no filter)", encoder.bandwidth);
  if (encoder.bandwidth > 0.0 && !encoder.Enabled())
    return fail("encoder.bandwidth", "needs encoder.ticks > 0: it filters the encoder's speed estimate", encoder.bandwidth);
  if (!(std::isfinite(actuator.lag) && actuator.lag >= 0.0 && actuator.lag <= 10.0))
    return fail("actuator.lag", "must be a time constant in [0, 10] s (0: an ideal drive)", actuator.lag);
  if (!(actuator.rate_limit > 0.0))
    return fail("actuator.rate_limit", "must be a number > 0 N m/s, or none for no limit", actuator.rate_limit);
  if (Problem p = events.Validate()) return p.In("events");
  return {};
}

Problem PlantEvents::Validate() const {
  auto fail = [](const char* key, const char* allowed, double got) {
    std::ostringstream os;
    os << allowed << " (got " << got << ")";
    return Problem(key, os.str());
  };
  if (std::isnan(load_time) || load_time < 0.0)
    return fail("load_time", "must be a time >= 0 s, or none for no load change", load_time);
  if (!(std::isfinite(load_fraction) && load_fraction > -0.9 && load_fraction <= 10.0))
    return fail("load_fraction", "must be a fraction in (-0.9, 10]: the load's change of mass and inertia", load_fraction);
  if (std::isnan(terrain_time) || terrain_time < 0.0)
    return fail("terrain_time", "must be a time >= 0 s, or none for no terrain change", terrain_time);
  if (!(std::isfinite(terrain_coulomb) && std::abs(terrain_coulomb) <= 1e4))
    return fail("terrain_coulomb", "must be a finite change of F_s in [-1e4, 1e4] N m", terrain_coulomb);
  if (!(std::isfinite(terrain_viscous) && std::abs(terrain_viscous) <= 1e4))
    return fail("terrain_viscous", "must be a finite change of F_v in [-1e4, 1e4] N m s", terrain_viscous);
  return {};
}

PlatformParams AfterEvents(const PlatformParams& p, const PlantEvents& events) {
  PlatformParams out = p;
  if (events.load_time < std::numeric_limits<double>::infinity()) {
    const double scale = 1.0 + events.load_fraction;
    out.m_c *= scale;
    out.I_zzc *= scale;
    // An identified plant keeps its inertia as base values: the load
    // scales them as a whole (the wheels' share with them).
    out.base_h11 *= scale;
    out.base_h12 *= scale;
    out.base_mca *= scale;
  }
  if (events.terrain_time < std::numeric_limits<double>::infinity()) {
    // A change that would make friction negative stops at zero: terrain
    // cannot push the robot.
    for (int i = 0; i < 2; ++i) {
      out.F_s[i] = std::max(0.0, out.F_s[i] + events.terrain_coulomb);
      out.F_v[i] = std::max(0.0, out.F_v[i] + events.terrain_viscous);
    }
  }
  return out;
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
  c.SetPlantSide(options);
  c.odometry = options.pose == PoseSource::kOdometry;
  VisitLaw(law, [&](const auto& l) {
    const double floor[2] = {l.GainFloor(0), l.GainFloor(1)}, ceiling[2] = {l.GainCeiling(0), l.GainCeiling(1)};
    c.metrics = MetricsSetup::Make(metrics, l.Adapts(), floor, ceiling);
  });
  c.initial = initial;
  return c;
}

void LoopConfig::SetPlantSide(const SimOptions& options) {
  delay = options.delay;
  encoder = options.encoder.Enabled();
  tick = encoder ? 2.0 * std::numbers::pi / options.encoder.ticks : 0.0;
  speed_filter = options.encoder.bandwidth;
  lag = options.actuator.lag;
  rate_limit = options.actuator.rate_limit;
  events = options.events.Any();
  torque_limit = options.torque_limit;
  substeps = options.substeps;
  divergence_bound = options.divergence_bound;
  speed_bound = options.speed_bound;
}

std::string DivergenceReason(bool bad_output, bool beyond, double t) {
  if (bad_output) return "non-finite torque or error at t = " + std::to_string(t) + " s";
  if (beyond) return "tracking error above the divergence bound at t = " + std::to_string(t) + " s";
  return "plant state non-finite or wheel speed above the bound after t = " + std::to_string(t) + " s";
}

RunResult Simulate(const WheelModel<double>& plant, const Controller& controller,
                   const Trajectory& trajectory, const SimOptions& options,
                   const MetricsOptions& metrics_options, const InitialState& initial,
                   std::vector<LogRow>* log, const WheelModel<double>* after, const ProgressHook* progress,
                   std::vector<ContactRow>* contact_log) {
  if (std::string msg = options.Validate(); !msg.empty()) throw std::invalid_argument("simulation." + msg);
  if (std::string msg = metrics_options.Validate(); !msg.empty())
    throw std::invalid_argument("metrics." + msg);
  if (std::string msg = initial.Validate(); !msg.empty()) throw std::invalid_argument("initial." + msg);

  const LoopConfig config =
      LoopConfig::Make(controller.model(), controller.law(), options, metrics_options, initial);
  const LoopTiming<double> timing =
      MakeTiming(config, options.control_period, options.duration, options.substeps, options.events);
  if (config.events && !after) throw InternalError("Simulate: a run with events needs the plant after them");
  const long n_steps = static_cast<long>(timing.steps);
  if (log) {
    log->clear();
    log->reserve(static_cast<std::size_t>(n_steps));
  }
  if (contact_log) {
    contact_log->clear();
    contact_log->reserve(static_cast<std::size_t>(n_steps));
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
      if (progress && n % kProgressSteps == 0) (*progress)(n, n_steps);
      const double t = static_cast<double>(n) * timing.ts;
      const ReferencePoint ref = trajectory.Eval(t);
      const StepOutcome<double> out = ClosedLoopStep(config, law, plant, timing, options.noise.seed, ref, t, true,
                                                     st, log || contact_log ? &trace : nullptr, after);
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
      // The reduced model's wheels roll without slipping.
      if (contact_log) contact_log->push_back({{trace.e_true[0], trace.e_true[1]}, {0.0, 0.0}, trace.drift});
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
