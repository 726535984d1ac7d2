#include "tuning/paired_test.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

namespace asmc::tuning {

SignedRankTest WilcoxonSignedRank(const std::vector<double>& d) {
  std::vector<double> nz;
  nz.reserve(d.size());
  for (double v : d) {
    if (!std::isfinite(v)) throw std::invalid_argument("WilcoxonSignedRank: a difference is not finite");
    if (v != 0.0) nz.push_back(v);
  }
  SignedRankTest t;
  t.n = static_cast<int>(nz.size());
  if (t.n == 0) return t;
  std::vector<int> order(nz.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return std::fabs(nz[a]) < std::fabs(nz[b]); });
  // Average ranks over runs of equal |d|; the tie term sum(t^3 - t).
  std::vector<double> rank(nz.size());
  double ties = 0.0;
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && std::fabs(nz[order[j + 1]]) == std::fabs(nz[order[i]])) ++j;
    const double r = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = r;
    const double run = static_cast<double>(j - i + 1);
    ties += run * run * run - run;
    i = j + 1;
  }
  for (std::size_t i = 0; i < nz.size(); ++i)
    if (nz[i] > 0.0) t.statistic += rank[i];
  const double n = t.n;
  if (t.n <= 40 && ties == 0.0) {
    // Exact: the number of subsets of {1..n} with each rank sum, over 2^n.
    const int max_sum = t.n * (t.n + 1) / 2;
    std::vector<double> count(static_cast<std::size_t>(max_sum) + 1, 0.0);
    count[0] = 1.0;
    for (int r = 1; r <= t.n; ++r)
      for (int s = max_sum; s >= r; --s) count[static_cast<std::size_t>(s)] += count[static_cast<std::size_t>(s - r)];
    double tail = 0.0;
    for (int s = static_cast<int>(std::lround(t.statistic)); s <= max_sum; ++s) tail += count[static_cast<std::size_t>(s)];
    t.p_value = std::min(1.0, tail / std::ldexp(1.0, t.n));
    t.exact = true;
    return t;
  }
  const double mean = n * (n + 1.0) / 4.0;
  const double var = n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - ties / 48.0;
  if (!(var > 0.0)) return t;  // every |d| tied and the sum at its mean: no evidence either way
  const double z = (t.statistic - mean - 0.5) / std::sqrt(var);
  t.p_value = std::min(1.0, 0.5 * std::erfc(z / std::sqrt(2.0)));
  return t;
}

std::vector<double> HolmAdjust(const std::vector<double>& p) {
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> adjusted(m, 1.0);
  double running = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    running = std::max(running, std::min(1.0, static_cast<double>(m - k) * p[order[k]]));
    adjusted[order[k]] = running;
  }
  return adjusted;
}

Interval PairedBootstrap(int n, const std::function<double(const std::vector<int>&)>& statistic, int resamples,
                         double confidence, std::uint64_t seed) {
  if (n < 1 || resamples < 2 || !(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("PairedBootstrap: needs n >= 1, resamples >= 2 and confidence in (0, 1)");
  std::mt19937_64 rng(seed);
  std::vector<int> idx(static_cast<std::size_t>(n));
  std::vector<double> values;
  values.reserve(static_cast<std::size_t>(resamples));
  for (int b = 0; b < resamples; ++b) {
    // The index from the top bits of a 64-bit draw (the same on every standard library).
    for (int& i : idx) i = static_cast<int>((rng() >> 11) * 0x1.0p-53 * n);
    values.push_back(statistic(idx));
  }
  std::sort(values.begin(), values.end());
  auto at = [&](double q) {
    const double pos = q * static_cast<double>(resamples - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  const double tail = 0.5 * (1.0 - confidence);
  return {at(tail), at(1.0 - tail)};
}

}  // namespace asmc::tuning
