#include "core/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/step_math.h"

namespace asmc {

Problem MetricsOptions::Validate() const {
  // A message is built only on failure: a valid run allocates nothing.
  if (!(std::isfinite(convergence_tolerance) && convergence_tolerance > 0.0)) {
    std::ostringstream os;
    os << "must be a finite number > 0 (got " << convergence_tolerance << ")";
    return {"convergence_tolerance", os.str()};
  }
  if (!(std::isfinite(reaching_tolerance) && reaching_tolerance > 0.0)) {
    std::ostringstream os;
    os << "must be a finite number > 0 (got " << reaching_tolerance << ")";
    return {"reaching_tolerance", os.str()};
  }
  return {};
}

MetricsSetup MetricsSetup::Make(const MetricsOptions& options, bool has_gain_bounds, const double k_min[2],
                                const double k_max[2]) {
  MetricsSetup p;
  p.convergence_tolerance = options.convergence_tolerance;
  p.reaching_tolerance = options.reaching_tolerance;
  p.has_gain_bounds = has_gain_bounds;
  for (int i = 0; i < 2; ++i) {
    p.k_min[i] = k_min[i];
    p.k_max[i] = k_max[i];
  }
  return p;
}

RunMetrics FinishMetrics(const MetricsSetup& p, const MetricsClock<double>& clock,
                         const MetricsState<double>& s, long requested_steps, bool diverged,
                         const std::string& reason, double divergence_error) {
  RunMetrics m;
  m.steps = static_cast<long>(s.steps);
  m.requested_steps = requested_steps;
  m.control_period = clock.ts;
  m.duration = static_cast<double>(m.steps) * clock.ts;
  m.ise = s.ise;
  m.iae = s.iae;
  m.max_error = s.max_error;
  m.tail_max = s.tail_max;
  m.tail_rms = s.tail_n > 0.0 ? std::sqrt(s.tail_sq / s.tail_n) : 0.0;
  m.convergence = s.convergence_time;
  m.converged = s.converged > 0.5;
  m.reached = s.reached > 0.5;
  m.reaching = m.reached ? s.reaching_time : m.duration;
  m.effort = s.effort;
  m.torque_peak = s.torque_peak;
  m.torque_peak_time = s.torque_peak_time;
  m.torque_peak_wheel[0] = s.tau_peak[0], m.torque_peak_wheel[1] = s.tau_peak[1];
  m.odometry_drift = s.odometry_drift;
  m.has_gain_bounds = p.has_gain_bounds;
  if (m.steps > 0) {
    const double n = static_cast<double>(m.steps);
    m.torque_rms = std::sqrt(s.sum_tau_sq / (2.0 * n));
    m.chattering = s.chattering / m.duration;
    for (int i = 0; i < 2; ++i) {
      m.gain_at_min[i] = p.has_gain_bounds ? s.at_min[i] / n : 0.0;
      m.gain_at_max[i] = p.has_gain_bounds ? s.at_max[i] / n : 0.0;
      m.k_lowest[i] = s.k_lowest[i];
      m.k_highest[i] = s.k_highest[i];
    }
  }
  if (p.has_gain_bounds && s.tail_n > 1.5) {
    const double tail_length = (s.tail_n - 1.0) * clock.ts;
    const double rise[2] = {(s.k_last[0] - s.k_tail[0]) / tail_length, (s.k_last[1] - s.k_tail[1]) / tail_length};
    m.gain_growth = std::max(rise[0], rise[1]);
    m.gain_drift = std::max(std::abs(rise[0]), std::abs(rise[1]));
    for (int i = 0; i < 2; ++i) {
      if (!(rise[i] > 0.0)) continue;
      // A gain that ends at K_max has no headroom left: count 1 % of its range.
      const double headroom = std::max(p.k_max[i] - s.k_last[i], 0.01 * std::max(1e-9, p.k_max[i] - p.k_min[i]));
      m.windup_rate = std::max(m.windup_rate, rise[i] / headroom);
    }
  }
  if (diverged) {
    // A run cut short never reports a small tail error: it scores at least
    // the largest error it reached.
    m.max_error = std::max(m.max_error, divergence_error);
    m.tail_max = std::max(m.tail_max, m.max_error);
    m.tail_rms = std::max(m.tail_rms, m.max_error);
    m.converged = false;
  }
  m.diverged = diverged;
  m.divergence_reason = diverged ? reason : std::string();
  return m;
}

double InertiaRatio(const WheelModel<double>& h0, const WheelModel<double>& plant) {
  return std::max((h0.h11 + h0.h12) / (plant.h11 + plant.h12), (h0.h11 - h0.h12) / (plant.h11 - plant.h12));
}

MetricsAccumulator::MetricsAccumulator(const MetricsOptions& options, double control_period,
                                       double requested_duration, bool has_gain_bounds, const double k_min[2],
                                       const double k_max[2])
    : setup_(MetricsSetup::Make(options, has_gain_bounds, k_min, k_max)) {
  clock_.ts = control_period;
  clock_.tail_start = requested_duration * (2.0 / 3.0);
  requested_steps_ = std::lround(requested_duration / control_period);
  InitMetrics(state_);
}

void MetricsAccumulator::Add(double t, const double e[2], const double s[2], const double tau[2],
                             const double k[2]) {
  AddMetrics(setup_, clock_, state_, t, e, s, tau, k, true);
}

RunMetrics MetricsAccumulator::Finish(bool diverged, const std::string& reason,
                                      double divergence_error) const {
  return FinishMetrics(setup_, clock_, state_, requested_steps_, diverged, reason, divergence_error);
}

}  // namespace asmc
