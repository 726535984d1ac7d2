#pragma once
/// Paired comparisons of two gain sets scored on the same members: the
/// one-sided Wilcoxon signed-rank test, Holm's step-down adjustment of a
/// family of such tests, and a paired bootstrap interval of the difference
/// of an ensemble statistic (`tune --controller auto`, docs/tuning.md
/// "Choosing the law").

#include <cstdint>
#include <functional>
#include <vector>

namespace asmc::tuning {

struct SignedRankTest {
  int n = 0;              ///< differences that are not zero (zeros are dropped)
  double statistic = 0;   ///< W+, the sum of the ranks of the positive differences
  double p_value = 1.0;   ///< one-sided: P(W+ >= statistic) when the differences are symmetric about 0
  bool exact = false;     ///< from the exact null distribution (n <= 40, no tied ranks), else normal
};

/// Tests that the paired differences `d` tend to be positive. Ranks of tied
/// |d| are averaged; the normal approximation has the tie correction and a
/// continuity correction of 1/2. Non-finite differences are an
/// std::invalid_argument.
SignedRankTest WilcoxonSignedRank(const std::vector<double>& d);

/// Holm's step-down adjustment: adjusted p-values (in the order given)
/// that hold the family-wise error rate at any level.
std::vector<double> HolmAdjust(const std::vector<double>& p);

struct Interval {
  double low = 0, high = 0;
};

/// The central `confidence` percentile interval of `statistic` over
/// `resamples` paired bootstrap resamples of the member indices 0..n-1
/// (each resample draws n indices with replacement), seeded by `seed`.
Interval PairedBootstrap(int n, const std::function<double(const std::vector<int>&)>& statistic, int resamples,
                         double confidence, std::uint64_t seed);

}  // namespace asmc::tuning
