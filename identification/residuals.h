#pragma once
/// Internal: the Ceres residual blocks of the two methods. Each lives in its
/// own translation unit because Ceres autodiff templates are slow to compile.

#include <ceres/ceres.h>

#include <array>
#include <deque>
#include <vector>

#include "identification/identify.h"

namespace asmc::ident::detail {

/// Residual ids of the data terms (for sigma and the Jacobian).
struct ResidualSet {
  std::vector<ceres::ResidualBlockId> data;
  std::vector<ceres::ResidualBlockId> other;  ///< continuity terms
  long data_residuals = 0;
};

/// Equation error: per sample and wheel, (H omega_dot + C + tau_f - tau) / scale.
/// omega_dot[f][i] is the smoothed derivative of file f, wheel i.
void AddEquationError(ceres::Problem& problem, double* theta, const std::vector<WheelLog>& logs,
                      const std::vector<std::array<std::vector<double>, 2>>& omega_dot,
                      const IdentOptions& options, double scale, ResidualSet& set);

/// Output error by multiple shooting: per segment, the simulated minus the
/// measured speeds (robustified per sample when a loss is set), and the
/// weighted mismatch between a segment's end and the next one's start.
/// `states` receives one 2-vector per segment (its initial speeds).
void AddOutputError(ceres::Problem& problem, double* theta, const std::vector<WheelLog>& logs,
                    const IdentOptions& options, double scale, std::deque<std::array<double, 2>>& states,
                    ResidualSet& set);

/// Fewest samples a shooting segment may have.
inline constexpr int kMinSegmentSamples = 10;
/// Samples per shooting segment; throws std::invalid_argument, naming the
/// option, when the segment is shorter than kMinSegmentSamples.
int SegmentSamples(const WheelLog& log, const IdentOptions& options);

}  // namespace asmc::ident::detail
