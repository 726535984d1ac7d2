#pragma once
/// Measurement noise of the sampled-data loop: a counter-based Gaussian
/// stream. Draw k of a member is a pure function of (its noise seed, the
/// control step, the channel), so the one-member loop and the lock-step
/// lanes read the same numbers without sharing a generator, a channel that
/// is switched off shifts no other channel, and the stream vectorises
/// (docs/model.md, "Measurement noise").

#include <cstdint>

#include "core/dynamics.h"
#include "core/lanes.h"

namespace asmc {

/// SplitMix64 of seed + (counter + 1) * golden (the same mix as MixSeed in
/// core/ensemble.h), on integers or integer lanes.
template <typename U>
inline U HashCounter(const U& seed, const U& counter) {
  U z = seed + (counter + 1ULL) * 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Two independent standard normal draws from one 64-bit hash by
/// Box-Muller: the high 32 bits give the radius, the low 32 the angle.
/// The radius is at most sqrt(2 ln 2^33), so draws are cut at 6.8 sigma.
template <typename V>
inline void NormalPair(const BitsOf<V>& seed, const BitsOf<V>& counter, V* z0, V* z1) {
  const BitsOf<V> h = HashCounter(seed, counter);
  const V hi = BitsToWhole(h >> 32);
  const V lo = BitsToWhole(h & 0xffffffffULL);
  const V u1 = (hi + 0.5) * 0x1p-32;  // (0, 1)
  const V u2 = lo * 0x1p-32;          // [0, 1)
  const V radius = Sqrt(-2.0 * Log(u1));
  V sn, cs;
  SinCos(6.28318530717958647692 * u2, &sn, &cs);
  *z0 = radius * cs;
  *z1 = radius * sn;
}

/// Standard deviations per state channel; channels are drawn in pairs
/// (x, y), (phi, omega1), (omega2, theta1), (theta2, -).
struct NoiseTable {
  double sigma[kStateSize] = {0, 0, 0, 0, 0, 0, 0};
  bool pair_on[4] = {false, false, false, false};
  bool any = false;
  static constexpr int kPairs[4][2] = {{kX, kY}, {kPhi, kOmega1}, {kOmega2, kTheta1}, {kTheta2, -1}};

  static NoiseTable Make(double position, double heading, double wheel_angle, double wheel_speed) {
    NoiseTable t;
    const double s[kStateSize] = {position, position, heading, wheel_angle, wheel_angle, wheel_speed, wheel_speed};
    for (int j = 0; j < kStateSize; ++j) t.sigma[j] = s[j];
    for (int p = 0; p < 4; ++p) {
      t.pair_on[p] = s[kPairs[p][0]] > 0.0 || (kPairs[p][1] >= 0 && s[kPairs[p][1]] > 0.0);
      t.any = t.any || t.pair_on[p];
    }
    return t;
  }
  /// The measured heading is the true one, bit for bit.
  bool HeadingExact() const { return !(sigma[kPhi] > 0.0); }
};

/// measured = x + sigma * N(0, 1) for control step `step` (a whole number
/// held in V), channel by channel.
template <typename V>
inline void MeasureWithNoise(const NoiseTable& table, const BitsOf<V>& seed, const V& step,
                             const V x[kStateSize], V measured[kStateSize]) {
  for (int j = 0; j < kStateSize; ++j) measured[j] = x[j];
  if (!table.any) return;
  const BitsOf<V> base = WholeToBits(step) * 4ULL;
  for (int p = 0; p < 4; ++p) {
    if (!table.pair_on[p]) continue;
    V z[2];
    NormalPair<V>(seed, base + static_cast<unsigned long long>(p), &z[0], &z[1]);
    for (int q = 0; q < 2; ++q) {
      const int j = NoiseTable::kPairs[p][q];
      if (j >= 0 && table.sigma[j] > 0.0) measured[j] = x[j] + table.sigma[j] * z[q];
    }
  }
}

}  // namespace asmc
