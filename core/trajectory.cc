#include "core/trajectory.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace asmc {

Problem PeriodicShape::Validate() const {
  std::ostringstream os;
  std::string key;
  if (!(std::isfinite(amplitude) && amplitude > 0.0))
    key = "amplitude", os << "must be a finite number > 0 (got " << amplitude << ")";
  else if (!(std::isfinite(period) && period > 0.0))
    key = "period", os << "must be a finite number > 0 (got " << period << ")";
  else if (!(std::isfinite(center[0]) && std::isfinite(center[1])))
    key = "center", os << "must be two finite numbers";
  else if (!(std::isfinite(start_time) && start_time >= 0.0))
    key = "start_time", os << "must be a finite number >= 0 (got " << start_time << ")";
  return {key, os.str()};
}

namespace {

/// Phase and its rate; the rate is 0 while waiting for the start.
struct Phase {
  double angle;
  double rate;
};

Phase PhaseAt(const PeriodicShape& s, double t) {
  const double w = 2.0 * std::numbers::pi / s.period;
  if (t < s.start_time) return {0.0, 0.0};
  return {w * (t - s.start_time), w};
}

std::string DescribeShape(const char* name, const PeriodicShape& s) {
  std::ostringstream os;
  os << name << " A=" << s.amplitude << " m, P=" << s.period << " s, centre=(" << s.center[0] << ", "
     << s.center[1] << "), start " << s.start_time << " s";
  return os.str();
}

}  // namespace

ReferencePoint InfinityTrajectory::Eval(double t) const {
  const Phase ph = PhaseAt(s_, t);
  const double w = ph.rate;
  const double A = s_.amplitude;
  const double s1 = std::sin(ph.angle), c1 = std::cos(ph.angle);
  const double s2 = 2.0 * s1 * c1, c2 = c1 * c1 - s1 * s1;  // double angle: one sine and cosine
  ReferencePoint r;
  r.p[0] = s_.center[0] + A * s1;
  r.p[1] = s_.center[1] + 0.5 * A * s2;
  r.v[0] = A * w * c1;
  r.v[1] = A * w * c2;
  r.a[0] = -A * w * w * s1;
  r.a[1] = -2.0 * A * w * w * s2;
  return r;
}

std::string InfinityTrajectory::Describe() const { return DescribeShape("infinity", s_); }

ReferencePoint CircleTrajectory::Eval(double t) const {
  const Phase ph = PhaseAt(s_, t);
  const double w = ph.rate;
  const double A = s_.amplitude;
  const double s1 = std::sin(ph.angle), c1 = std::cos(ph.angle);
  ReferencePoint r;
  r.p[0] = s_.center[0] + A * c1;
  r.p[1] = s_.center[1] + A * s1;
  r.v[0] = -A * w * s1;
  r.v[1] = A * w * c1;
  r.a[0] = -A * w * w * c1;
  r.a[1] = -A * w * w * s1;
  return r;
}

std::string CircleTrajectory::Describe() const { return DescribeShape("circle", s_); }

SplineTrajectory::SplineTrajectory(std::vector<double> t, std::vector<double> x, std::vector<double> y)
    : t_(std::move(t)) {
  coord_[0] = std::move(x);
  coord_[1] = std::move(y);
  const std::size_t n = t_.size();
  if (n < 2) throw std::invalid_argument("waypoints: need at least 2 points");
  if (coord_[0].size() != n || coord_[1].size() != n)
    throw std::invalid_argument("waypoints: t, x and y must have the same length");
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(t_[k]) || !std::isfinite(coord_[0][k]) || !std::isfinite(coord_[1][k]))
      throw std::invalid_argument("waypoints: point " + std::to_string(k + 1) + " is not finite");
    if (k > 0 && !(t_[k] > t_[k - 1]))
      throw std::invalid_argument("waypoints: time must increase strictly (point " + std::to_string(k + 1) +
                                  ")");
  }
  // Clamped spline (zero end slopes): tridiagonal system for the knot
  // second derivatives M, solved with the Thomas algorithm.
  for (int c = 0; c < 2; ++c) {
    const std::vector<double>& yv = coord_[c];
    std::vector<double> diag(n), upper(n), lower(n), rhs(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double hl = k > 0 ? t_[k] - t_[k - 1] : 0.0;
      const double hr = k + 1 < n ? t_[k + 1] - t_[k] : 0.0;
      const double sl = k > 0 ? (yv[k] - yv[k - 1]) / hl : 0.0;  // end slope 0
      const double sr = k + 1 < n ? (yv[k + 1] - yv[k]) / hr : 0.0;
      lower[k] = hl / 6.0;
      diag[k] = (hl + hr) / 3.0;
      upper[k] = hr / 6.0;
      rhs[k] = sr - sl;
    }
    for (std::size_t k = 1; k < n; ++k) {
      const double w = lower[k] / diag[k - 1];
      diag[k] -= w * upper[k - 1];
      rhs[k] -= w * rhs[k - 1];
    }
    std::vector<double>& m = m_[c];
    m.assign(n, 0.0);
    m[n - 1] = rhs[n - 1] / diag[n - 1];
    for (std::size_t k = n - 1; k-- > 0;) m[k] = (rhs[k] - upper[k] * m[k + 1]) / diag[k];
  }
}

ReferencePoint SplineTrajectory::Eval(double t) const {
  ReferencePoint r{};
  if (t <= t_.front() || t >= t_.back()) {
    const std::size_t k = t <= t_.front() ? 0 : t_.size() - 1;
    for (int c = 0; c < 2; ++c) r.p[c] = coord_[c][k];
    return r;
  }
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
  const double h = t_[k + 1] - t_[k];
  const double A = (t_[k + 1] - t) / h;
  const double B = (t - t_[k]) / h;
  for (int c = 0; c < 2; ++c) {
    const double y0 = coord_[c][k], y1 = coord_[c][k + 1];
    const double m0 = m_[c][k], m1 = m_[c][k + 1];
    r.p[c] = A * y0 + B * y1 + ((A * A * A - A) * m0 + (B * B * B - B) * m1) * h * h / 6.0;
    r.v[c] = (y1 - y0) / h + ((1.0 - 3.0 * A * A) * m0 + (3.0 * B * B - 1.0) * m1) * h / 6.0;
    r.a[c] = A * m0 + B * m1;
  }
  return r;
}

std::string SplineTrajectory::Describe() const {
  std::ostringstream os;
  os << "waypoints: " << t_.size() << " points, t in [" << t_.front() << ", " << t_.back()
     << "] s, clamped cubic spline";
  return os.str();
}

}  // namespace asmc
