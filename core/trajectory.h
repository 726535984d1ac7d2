#pragma once
/// Reference trajectories y_d(t) for the look-ahead point Pc with analytic
/// first and second derivatives (docs/equations.md section 5). Positions in m, time in s.

#include "core/problem.h"
#include <memory>
#include <string>
#include <vector>

namespace asmc {

/// y_d, y_d_dot, y_d_ddot at one instant (one per lane for lanes).
template <typename V>
struct ReferenceT {
  V p[2];  ///< [m]
  V v[2];  ///< [m/s]
  V a[2];  ///< [m/s^2]
};
using ReferencePoint = ReferenceT<double>;

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual ReferencePoint Eval(double t) const = 0;
  virtual std::string Describe() const = 0;
};

/// Periodic shapes. Before start_time the reference rests at its value at
/// start_time (zero velocity and acceleration); after it the phase is
/// w (t - start_time), w = 2 pi / period.
struct PeriodicShape {
  double amplitude = 1.5;  ///< A [m]
  double period = 30.0;    ///< P [s]
  double center[2] = {0.0, 0.0};
  double start_time = 0.0;  ///< [s]

  /// Empty when valid, else "key: what is allowed (got value)".
  Problem Validate() const;
};

/// Lemniscate of Gerono: y_d = c + (A sin(w t), (A/2) sin(2 w t)).
class InfinityTrajectory final : public Trajectory {
 public:
  explicit InfinityTrajectory(const PeriodicShape& shape) : s_(shape) {}
  ReferencePoint Eval(double t) const override;
  std::string Describe() const override;

 private:
  PeriodicShape s_;
};

/// Circle: y_d = c + (A cos(w t), A sin(w t)).
class CircleTrajectory final : public Trajectory {
 public:
  explicit CircleTrajectory(const PeriodicShape& shape) : s_(shape) {}
  ReferencePoint Eval(double t) const override;
  std::string Describe() const override;

 private:
  PeriodicShape s_;
};

/// Clamped cubic spline through waypoints (t_k, x_k, y_k): C2 inside, zero
/// velocity at both ends, so y_d_ddot is continuous and the platform may
/// start and finish at rest. Outside [t_0, t_n] it holds the end point.
class SplineTrajectory final : public Trajectory {
 public:
  /// Throws std::invalid_argument unless there are at least 2 points, all
  /// finite, with strictly increasing times.
  SplineTrajectory(std::vector<double> t, std::vector<double> x, std::vector<double> y);
  ReferencePoint Eval(double t) const override;
  std::string Describe() const override;
  double StartTime() const { return t_.front(); }
  double EndTime() const { return t_.back(); }

 private:
  std::vector<double> t_;
  std::vector<double> coord_[2];  // knot values
  std::vector<double> m_[2];      // second derivatives at the knots
};

}  // namespace asmc
