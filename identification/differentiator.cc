#include "identification/differentiator.h"

#include <Eigen/Dense>
#include <sstream>
#include <stdexcept>

namespace asmc::ident {

std::string DifferentiatorOptions::Validate() const {
  std::ostringstream os;
  if (order < 1 || order > 10)
    os << "order: must be a whole number in [1, 10] (got " << order << ")";
  else if (window < order + 2 || window % 2 == 0)
    os << "window: must be an odd number of samples >= order + 2 (got " << window << ")";
  return os.str();
}

namespace {

/// Weights w such that sum_j w_j y[start + j] is the derivative `deriv`
/// (0 or 1) of the LS polynomial over the window at offset `at` (in samples).
Eigen::VectorXd Weights(int window, int order, double at, int deriv) {
  Eigen::MatrixXd V(window, order + 1);
  for (int j = 0; j < window; ++j) {
    double p = 1.0;
    for (int k = 0; k <= order; ++k) {
      V(j, k) = p;
      p *= static_cast<double>(j) - at;
    }
  }
  // Coefficient vector a = (V^T V)^-1 V^T y; value = a0, slope = a1.
  const Eigen::MatrixXd P = (V.transpose() * V).ldlt().solve(V.transpose());
  return P.row(deriv).transpose();
}

std::vector<double> Apply(const std::vector<double>& y, const DifferentiatorOptions& o, int deriv,
                          double scale) {
  if (std::string m = o.Validate(); !m.empty()) throw std::invalid_argument("differentiator." + m);
  const int n = static_cast<int>(y.size());
  if (n < o.window)
    throw std::invalid_argument("differentiator.window: " + std::to_string(o.window) +
                                " samples is more than the " + std::to_string(n) + " in the log");
  const int half = o.window / 2;
  std::vector<double> out(static_cast<std::size_t>(n));
  const Eigen::VectorXd centre = Weights(o.window, o.order, half, deriv);
  for (int k = half; k < n - half; ++k) {
    double s = 0.0;
    for (int j = 0; j < o.window; ++j) s += centre[j] * y[static_cast<std::size_t>(k - half + j)];
    out[static_cast<std::size_t>(k)] = s * scale;
  }
  for (int k = 0; k < half; ++k) {
    const Eigen::VectorXd w = Weights(o.window, o.order, k, deriv);
    double head = 0.0, tail = 0.0;
    for (int j = 0; j < o.window; ++j) head += w[j] * y[static_cast<std::size_t>(j)];
    out[static_cast<std::size_t>(k)] = head * scale;
    const Eigen::VectorXd wt = Weights(o.window, o.order, o.window - 1 - k, deriv);
    for (int j = 0; j < o.window; ++j) tail += wt[j] * y[static_cast<std::size_t>(n - o.window + j)];
    out[static_cast<std::size_t>(n - 1 - k)] = tail * scale;
  }
  return out;
}

}  // namespace

std::vector<double> SmoothDerivative(const std::vector<double>& y, double dt,
                                     const DifferentiatorOptions& o) {
  return Apply(y, o, 1, 1.0 / dt);
}

std::vector<double> SmoothValue(const std::vector<double>& y, const DifferentiatorOptions& o) {
  return Apply(y, o, 0, 1.0);
}

}  // namespace asmc::ident
