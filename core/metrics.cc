#include "core/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace asmc {

std::string MetricsOptions::Validate() const {
  std::ostringstream os;
  if (!(std::isfinite(convergence_tolerance) && convergence_tolerance > 0.0))
    os << "convergence_tolerance: must be a finite number > 0 (got " << convergence_tolerance << ")";
  else if (!(std::isfinite(reaching_tolerance) && reaching_tolerance > 0.0))
    os << "reaching_tolerance: must be a finite number > 0 (got " << reaching_tolerance << ")";
  return os.str();
}

MetricsAccumulator::MetricsAccumulator(const MetricsOptions& options, double control_period,
                                       double requested_duration, bool has_gain_bounds, const double k_min[2],
                                       const double k_max[2])
    : opt_(options),
      ts_(control_period),
      tail_start_(requested_duration * (2.0 / 3.0)),
      requested_steps_(std::lround(requested_duration / control_period)) {
  m_.has_gain_bounds = has_gain_bounds;
  for (int i = 0; i < 2; ++i) {
    k_min_[i] = k_min[i];
    k_max_[i] = k_max[i];
    m_.k_lowest[i] = std::numeric_limits<double>::infinity();
    m_.k_highest[i] = -std::numeric_limits<double>::infinity();
  }
}

void MetricsAccumulator::Add(double t, const double e[2], const double s[2], const double tau[2],
                             const double k[2]) {
  const double e2 = e[0] * e[0] + e[1] * e[1];
  const double en = std::sqrt(e2);
  m_.ise += e2 * ts_;
  m_.iae += en * ts_;
  m_.max_error = std::max(m_.max_error, en);
  if (t >= tail_start_) {
    tail_sq_ += e2;
    ++tail_n_;
    m_.tail_max_error = std::max(m_.tail_max_error, en);
  }
  if (en > opt_.convergence_tolerance) m_.convergence_time = t + ts_;
  if (!m_.reached && std::max(std::abs(s[0]), std::abs(s[1])) <= opt_.reaching_tolerance) {
    m_.reached = true;
    m_.reaching_time = t;
  }
  const double tau2 = tau[0] * tau[0] + tau[1] * tau[1];
  sum_tau_sq_ += tau2;
  m_.effort += tau2 * ts_;
  m_.torque_peak = std::max({m_.torque_peak, std::abs(tau[0]), std::abs(tau[1])});
  if (m_.steps > 0) m_.chattering += std::abs(tau[0] - last_tau_[0]) + std::abs(tau[1] - last_tau_[1]);
  last_tau_[0] = tau[0];
  last_tau_[1] = tau[1];
  for (int i = 0; i < 2; ++i) {
    if (k[i] <= k_min_[i]) ++at_min_[i];
    if (k[i] >= k_max_[i]) ++at_max_[i];
    m_.k_lowest[i] = std::min(m_.k_lowest[i], k[i]);
    m_.k_highest[i] = std::max(m_.k_highest[i], k[i]);
  }
  ++m_.steps;
  last_t_ = t;
  m_.converged = en <= opt_.convergence_tolerance;
}

RunMetrics MetricsAccumulator::Finish(bool diverged, const std::string& reason,
                                      double divergence_error) const {
  RunMetrics m = m_;
  m.duration = static_cast<double>(m.steps) * ts_;
  m.requested_steps = requested_steps_;
  m.tail_rms_error = tail_n_ > 0 ? std::sqrt(tail_sq_ / static_cast<double>(tail_n_)) : 0.0;
  if (m.steps > 0) {
    const double n = static_cast<double>(m.steps);
    m.torque_rms = std::sqrt(sum_tau_sq_ / (2.0 * n));
    m.chattering /= m.duration;
    for (int i = 0; i < 2; ++i) {
      m.gain_at_min[i] = m.has_gain_bounds ? static_cast<double>(at_min_[i]) / n : 0.0;
      m.gain_at_max[i] = m.has_gain_bounds ? static_cast<double>(at_max_[i]) / n : 0.0;
    }
  } else {
    for (int i = 0; i < 2; ++i) m.k_lowest[i] = m.k_highest[i] = 0.0;
  }
  if (!m.reached) m.reaching_time = m.duration;
  if (diverged) {
    // A run cut short never reports a small tail error: it scores at least
    // the largest error it reached.
    m.max_error = std::max(m.max_error, divergence_error);
    m.tail_max_error = std::max(m.tail_max_error, m.max_error);
    m.tail_rms_error = std::max(m.tail_rms_error, m.max_error);
  }
  m.diverged = diverged;
  m.divergence_reason = diverged ? reason : std::string();
  if (diverged) m.converged = false;
  return m;
}

}  // namespace asmc
