#pragma once
/// Internal: the Ceres residual blocks of the two methods. Each lives in its
/// own translation unit because Ceres autodiff templates are slow to compile.

#include <ceres/ceres.h>

#include <array>
#include <deque>
#include <memory>
#include <vector>

#include "identification/identify.h"
#include "identification/jet_constant.h"

namespace asmc::ident::detail {

/// The free parameters packed into the one Ceres parameter block a fit
/// solves for, so autodiff carries derivatives for them alone. The block
/// has kSmallBlock entries when that many suffice, else kParamCount; the
/// entries past `count` are padding the fit holds constant. A residual
/// rebuilds the whole vector from the block and the fixed values.
struct Packing {
  static constexpr int kSmallBlock = 8;
  std::array<double, kParamCount> fixed{};  ///< the whole vector; free entries come from the block
  std::array<int, kParamCount> index{};     ///< parameter of block entry a, a < count
  int count = 0;
  int block = 0;  ///< kSmallBlock or kParamCount

  Packing() = default;
  Packing(const std::array<double, kParamCount>& theta, const std::vector<int>& free);

  template <typename T>
  void Unpack(const T* x, T* theta) const {
    for (int i = 0; i < kParamCount; ++i) theta[i] = T(fixed[static_cast<std::size_t>(i)]);
    // The free entries, as one jump into straight-line stores rather than a
    // loop: this runs in every residual evaluation, and the loop's counting
    // cost 16 of a per-sample equation-error residual's 191 instructions.
    static_assert(kParamCount == 16, "one case per parameter below");
    // clang-format off
    switch (count) {
#define ASMC_UNPACK(k) case k: theta[index[static_cast<std::size_t>(k - 1)]] = x[k - 1]; [[fallthrough]];
      ASMC_UNPACK(16) ASMC_UNPACK(15) ASMC_UNPACK(14) ASMC_UNPACK(13) ASMC_UNPACK(12) ASMC_UNPACK(11)
      ASMC_UNPACK(10) ASMC_UNPACK(9) ASMC_UNPACK(8) ASMC_UNPACK(7) ASMC_UNPACK(6) ASMC_UNPACK(5)
      ASMC_UNPACK(4) ASMC_UNPACK(3) ASMC_UNPACK(2) ASMC_UNPACK(1)
#undef ASMC_UNPACK
      default: break;
    }
    // clang-format on
  }
  /// The block of a whole vector (padding 0).
  std::array<double, kParamCount> Pack(const std::array<double, kParamCount>& theta) const;
};

/// Residual ids of the data terms (for sigma and the Jacobian). The residual
/// blocks point into `storage` (functors held in arrays rather than one heap
/// object each), so a set must outlive every evaluation of its problem.
struct ResidualSet {
  std::vector<ceres::ResidualBlockId> data;
  std::vector<ceres::ResidualBlockId> other;  ///< continuity terms
  long data_residuals = 0;
  std::vector<std::size_t> log_states;  ///< multiple shooting: segment states per log, in log order
  std::vector<std::shared_ptr<const void>> storage;
};

/// Equation error: per sample and wheel, (H omega_dot + C + tau_f - tau) / scale.
/// omega_dot[f][i] is the smoothed derivative of file f, wheel i; `x` is
/// the packed block of `pack`, which must outlive the problem.
///
/// The residual is linear in the ten base quantities (H_sum, H_diff, m_c a,
/// the friction levels, the offsets and F_turn), whatever the
/// parametrisation. Without a robust loss the samples are therefore
/// compressed into one block of 11 residuals, R [z(theta); -1], with R^T R
/// the Gram matrix of the regressors and the torques: the same cost,
/// gradient and J^T J as the per-sample residuals, at a cost per iteration
/// that does not grow with the log. With a loss, each sample is its own block.
void AddEquationError(ceres::Problem& problem, double* x, const Packing& pack, const std::vector<WheelLog>& logs,
                      const std::vector<std::array<std::vector<double>, 2>>& omega_dot,
                      const IdentOptions& options, double scale, ResidualSet& set);
/// The per-sample blocks, whatever the loss (AddEquationError with a loss).
void AddEquationErrorPerSample(ceres::Problem& problem, double* x, const Packing& pack,
                               const std::vector<WheelLog>& logs,
                               const std::vector<std::array<std::vector<double>, 2>>& omega_dot,
                               const IdentOptions& options, double scale, ResidualSet& set);

/// Output error by multiple shooting: per segment, the simulated minus the
/// measured speeds (robustified per sample when a loss is set), and the
/// weighted mismatch between a segment's end and the next one's start.
/// `states` receives one 2-vector per segment (its initial speeds: the
/// measured ones, or those of `given` where it has a list of the log's
/// length), and `set.log_states` the count per log.
void AddOutputError(ceres::Problem& problem, double* x, const Packing& pack, const std::vector<WheelLog>& logs,
                    const IdentOptions& options, double scale, std::deque<std::array<double, 2>>& states,
                    ResidualSet& set, const SegmentStates* given = nullptr);

/// Fewest samples a shooting segment may have.
inline constexpr int kMinSegmentSamples = 10;
/// Samples per shooting segment; throws std::invalid_argument, naming the
/// option, when the segment is shorter than kMinSegmentSamples.
int SegmentSamples(const WheelLog& log, const IdentOptions& options);

}  // namespace asmc::ident::detail
