#pragma once
/// Lock-step lanes: N values that go through the same arithmetic, one per
/// ensemble member, stored side by side (structure of arrays) so that each
/// operator is a fixed-size loop the compiler turns into vector
/// instructions. The step math of the simulator is written once, as
/// templates on the value type V, and instantiated with V = double (one
/// run) and V = Lanes<N> (N members in lock-step). Every operation on a
/// lane is the same IEEE operation as on a double, so a member's result
/// does not depend on which path ran it.

#include <bit>
#include <cmath>
#include <cstdint>

namespace asmc {

/// Four doubles in one vector register (GCC vector extension): AVX2 holds
/// one, the x86-64 baseline splits it into two SSE2 registers.
typedef double LaneVec __attribute__((vector_size(32)));
typedef long long LaneVecMask __attribute__((vector_size(32)));
inline constexpr int kVecWidth = 4;

template <int N>
struct LaneMask {
  static_assert(N % kVecWidth == 0, "lanes come in groups of four");
  LaneVecMask m[N / kVecWidth];
  long long operator[](int l) const { return m[l / kVecWidth][l % kVecWidth]; }
  void Set(int l, bool on) { m[l / kVecWidth][l % kVecWidth] = on ? -1 : 0; }
};

template <int N>
struct Lanes {
  static_assert(N % kVecWidth == 0, "lanes come in groups of four");
  LaneVec v[N / kVecWidth];
  Lanes() = default;
  Lanes(double x) {  // NOLINT: broadcast a constant to every lane
    for (int g = 0; g < N / kVecWidth; ++g) v[g] = LaneVec{x, x, x, x};
  }
  double operator[](int l) const { return v[l / kVecWidth][l % kVecWidth]; }
  void Set(int l, double x) { v[l / kVecWidth][l % kVecWidth] = x; }
};

/// Four unsigned 64-bit integers (hashes of the noise stream, bit patterns).
typedef unsigned long long LaneVecU __attribute__((vector_size(32)));

/// N unsigned 64-bit integers side by side, for counter-based noise.
template <int N>
struct ULanes {
  static_assert(N % kVecWidth == 0, "lanes come in groups of four");
  LaneVecU v[N / kVecWidth];
  ULanes() = default;
  ULanes(unsigned long long x) {  // NOLINT: broadcast a constant to every lane
    for (int g = 0; g < N / kVecWidth; ++g) v[g] = LaneVecU{x, x, x, x};
  }
  unsigned long long operator[](int l) const { return v[l / kVecWidth][l % kVecWidth]; }
  void Set(int l, unsigned long long x) { v[l / kVecWidth][l % kVecWidth] = x; }
};

#define ASMC_ULANE_BINARY(op)                                                      \
  template <int N>                                                                 \
  inline ULanes<N> operator op(const ULanes<N>& a, const ULanes<N>& b) {           \
    ULanes<N> r;                                                                   \
    for (int g = 0; g < N / kVecWidth; ++g) r.v[g] = a.v[g] op b.v[g];             \
    return r;                                                                      \
  }                                                                                \
  template <int N>                                                                 \
  inline ULanes<N> operator op(const ULanes<N>& a, unsigned long long b) {         \
    return a op ULanes<N>(b);                                                      \
  }
ASMC_ULANE_BINARY(+)
ASMC_ULANE_BINARY(*)
ASMC_ULANE_BINARY(^)
ASMC_ULANE_BINARY(|)
ASMC_ULANE_BINARY(&)
#undef ASMC_ULANE_BINARY
template <int N>
inline ULanes<N> operator>>(const ULanes<N>& a, int k) {
  ULanes<N> r;
  for (int g = 0; g < N / kVecWidth; ++g) r.v[g] = a.v[g] >> k;
  return r;
}

#define ASMC_LANE_BINARY(op)                                           \
  template <int N>                                                     \
  inline Lanes<N> operator op(const Lanes<N>& a, const Lanes<N>& b) {  \
    Lanes<N> r;                                                        \
    for (int g = 0; g < N / kVecWidth; ++g) r.v[g] = a.v[g] op b.v[g]; \
    return r;                                                          \
  }                                                                    \
  template <int N>                                                     \
  inline Lanes<N> operator op(const Lanes<N>& a, double b) {           \
    return a op Lanes<N>(b);                                           \
  }                                                                    \
  template <int N>                                                     \
  inline Lanes<N> operator op(double a, const Lanes<N>& b) {           \
    return Lanes<N>(a) op b;                                           \
  }                                                                    \
  template <int N>                                                     \
  inline Lanes<N>& operator op##=(Lanes<N>& a, const Lanes<N>& b) {    \
    a = a op b;                                                        \
    return a;                                                          \
  }
ASMC_LANE_BINARY(+)
ASMC_LANE_BINARY(-)
ASMC_LANE_BINARY(*)
ASMC_LANE_BINARY(/)
#undef ASMC_LANE_BINARY

template <int N>
inline Lanes<N> operator-(const Lanes<N>& a) {
  Lanes<N> r;
  for (int g = 0; g < N / kVecWidth; ++g) r.v[g] = -a.v[g];
  return r;
}

#define ASMC_LANE_COMPARE(op)                                            \
  template <int N>                                                       \
  inline LaneMask<N> operator op(const Lanes<N>& a, const Lanes<N>& b) { \
    LaneMask<N> r;                                                       \
    for (int g = 0; g < N / kVecWidth; ++g) r.m[g] = a.v[g] op b.v[g];   \
    return r;                                                            \
  }                                                                      \
  template <int N>                                                       \
  inline LaneMask<N> operator op(const Lanes<N>& a, double b) {          \
    return a op Lanes<N>(b);                                             \
  }
ASMC_LANE_COMPARE(<)
ASMC_LANE_COMPARE(<=)
ASMC_LANE_COMPARE(>)
ASMC_LANE_COMPARE(>=)
ASMC_LANE_COMPARE(==)
#undef ASMC_LANE_COMPARE

template <int N>
inline LaneMask<N> operator&&(const LaneMask<N>& a, const LaneMask<N>& b) {
  LaneMask<N> r;
  for (int g = 0; g < N / kVecWidth; ++g) r.m[g] = a.m[g] & b.m[g];
  return r;
}
template <int N>
inline LaneMask<N> operator||(const LaneMask<N>& a, const LaneMask<N>& b) {
  LaneMask<N> r;
  for (int g = 0; g < N / kVecWidth; ++g) r.m[g] = a.m[g] | b.m[g];
  return r;
}
template <int N>
inline LaneMask<N> operator!(const LaneMask<N>& a) {
  LaneMask<N> r;
  for (int g = 0; g < N / kVecWidth; ++g) r.m[g] = ~a.m[g];
  return r;
}

/// cond ? a : b, lane by lane (a plain conditional for scalars).
template <typename T>
inline T Select(bool cond, const T& a, const T& b) {
  return cond ? a : b;
}
template <int N>
inline Lanes<N> Select(const LaneMask<N>& c, const Lanes<N>& a, const Lanes<N>& b) {
  Lanes<N> r;
  for (int g = 0; g < N / kVecWidth; ++g) r.v[g] = c.m[g] ? a.v[g] : b.v[g];
  return r;
}

inline double Abs(double x) { return std::abs(x); }
template <int N>
inline Lanes<N> Abs(const Lanes<N>& a) {
  Lanes<N> r;
  const LaneVecMask no_sign = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL,
                               0x7fffffffffffffffLL};
  for (int g = 0; g < N / kVecWidth; ++g) r.v[g] = (LaneVec)((LaneVecMask)a.v[g] & no_sign);
  return r;
}
inline double Sqrt(double x) { return std::sqrt(x); }
template <int N>
inline Lanes<N> Sqrt(const Lanes<N>& a) {
  Lanes<N> r;
  for (int g = 0; g < N / kVecWidth; ++g)
    for (int k = 0; k < kVecWidth; ++k) r.v[g][k] = std::sqrt(a.v[g][k]);
  return r;
}
/// max / min as (a < b ? b : a), the same for scalars and lanes.
template <typename V>
inline V Max(const V& a, const V& b) {
  return Select(a < b, b, a);
}
template <typename V>
inline V Min(const V& a, const V& b) {
  return Select(b < a, b, a);
}
template <typename V>
inline V Clamp(const V& v, const V& lo, const V& hi) {
  return Select(v < lo, lo, Select(hi < v, hi, v));
}
/// True for finite values: x - x is 0 only for finite x (NaN and inf give NaN).
inline bool IsFinite(double x) { return x - x == 0.0; }
template <int N>
inline LaneMask<N> IsFinite(const Lanes<N>& a) {
  return (a - a) == 0.0;
}

/// Round to the nearest integer (ties to even) for |x| < 2^51, by the
/// magic-number trick, which vectorises where a library call does not.
template <typename V>
inline V RoundNearest(const V& x) {
  const double magic = 6755399441055744.0;  // 1.5 * 2^52
  return (x + magic) - magic;
}

/// The argument reduction and kernel polynomials of SinCos: x = k pi/2 + r
/// with k = RoundNearest(x 2/pi) given as kd = x 2/pi + 1.5 2^52 (so that
/// kd - 1.5 2^52 is k), and sin r, cos r on [-pi/4, pi/4].
template <typename V>
inline void SinCosKernel(const V& x, const V& kd, V* k_out, V* sin_r, V* cos_r) {
  const double pio2_1 = 1.57079632673412561417e+00;  // first 33 bits of pi/2
  const double pio2_2 = 6.07710050630396597660e-11;
  const double pio2_3 = 2.02226624871116645580e-21;
  const V k = kd - 6755399441055744.0;
  const V r = ((x - k * pio2_1) - k * pio2_2) - k * pio2_3;
  const V z = r * r;
  *k_out = k;
  *sin_r = r + r * z *
                   (-1.66666666666666324348e-01 +
                    z * (8.33333333332248946124e-03 +
                         z * (-1.98412698298579493134e-04 +
                              z * (2.75573137070700676789e-06 +
                                   z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
  *cos_r = 1.0 - 0.5 * z +
           z * z *
               (4.16666666666666019037e-02 +
                z * (-1.38888888888741095749e-03 +
                     z * (2.48015872894767294178e-05 +
                          z * (-2.75573143513906633035e-07 +
                               z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
}
inline constexpr double kTwoOverPi = 6.36619772367581382433e-01;

/// sin and cos together, accurate to about an ulp for |x| < 1e6: Cody-Waite
/// reduction by pi/2 and the fdlibm kernel polynomials on [-pi/4, pi/4],
/// branch-free so that it vectorises. Used by the simulator's step math for
/// scalars and lanes alike; both give the same bits.
template <typename V>
inline void SinCos(const V& x, V* s, V* c) {
  V k, sp, cp;
  SinCosKernel(x, x * kTwoOverPi + 6755399441055744.0, &k, &sp, &cp);
  // Quadrant q = k mod 4 in {0, 1, 2, 3}, in floating point.
  const V quarter = k * 0.25;
  V fl = RoundNearest(quarter);
  fl = Select(quarter < fl, fl - 1.0, fl);
  const V q = k - 4.0 * fl;
  const V swap_s = Select(q == 1.0 || q == 3.0, cp, sp);
  const V swap_c = Select(q == 1.0 || q == 3.0, sp, cp);
  *s = Select(q >= 2.0, -swap_s, swap_s);
  *c = Select(q == 1.0 || q == 2.0, -swap_c, swap_c);
}
/// The same for one double, with the quadrant read from the low bits of
/// kd: below 2^51 in magnitude, kd's significand holds 2^51 + k, and
/// 2^51 + k = k (mod 4). The same values as the lanes' quadrant in floating
/// point, in fewer instructions: the sat control step executes 297 instead
/// of 334 (scripts/flops.sh). One case per quadrant, so that each path only
/// copies and negates SSE registers: with two selects GCC swapped sin and
/// cos through a general register, a round trip on the step's critical path.
inline void SinCos(double x, double* s, double* c) {
  const double kd = x * kTwoOverPi + 6755399441055744.0;
  double k, sp, cp;
  SinCosKernel(x, kd, &k, &sp, &cp);
  switch (std::bit_cast<std::uint64_t>(kd) & 3) {
    case 0:
      *s = sp, *c = cp;
      break;
    case 1:
      *s = cp, *c = -sp;
      break;
    case 2:
      *s = -sp, *c = -cp;
      break;
    default:
      *s = -cp, *c = sp;
      break;
  }
}

/// The unsigned integer type with the bit pattern of V (uint64 per lane).
template <typename V>
struct BitsType;
template <>
struct BitsType<double> {
  using type = std::uint64_t;
};
template <int N>
struct BitsType<Lanes<N>> {
  using type = ULanes<N>;
};
template <typename V>
using BitsOf = typename BitsType<V>::type;

inline std::uint64_t ToBits(double x) { return std::bit_cast<std::uint64_t>(x); }
inline double FromBits(std::uint64_t b) { return std::bit_cast<double>(b); }
template <int N>
inline ULanes<N> ToBits(const Lanes<N>& a) {
  ULanes<N> r;
  for (int g = 0; g < N / kVecWidth; ++g) r.v[g] = (LaneVecU)a.v[g];
  return r;
}
template <int N>
inline Lanes<N> FromBits(const ULanes<N>& a) {
  Lanes<N> r;
  for (int g = 0; g < N / kVecWidth; ++g) r.v[g] = (LaneVec)a.v[g];
  return r;
}

/// The whole number n (0 <= n < 2^52, held in a double) as an integer, by
/// its bit pattern: vectorises where a conversion instruction may not exist.
template <typename V>
inline BitsOf<V> WholeToBits(const V& n) {
  return ToBits(n + 4503599627370496.0) ^ 0x4330000000000000ULL;
}
/// An integer below 2^52 as a double, exactly (the inverse of WholeToBits).
template <typename U>
inline auto BitsToWhole(const U& u) {
  return FromBits(u | 0x4330000000000000ULL) - 4503599627370496.0;
}

/// Natural logarithm of a positive, finite, normal x: fdlibm's reduction
/// x = 2^k (1 + f) with 1 + f in [sqrt(2)/2, sqrt(2)) and its polynomial in
/// s = f / (2 + f) (error below an ulp), branch-free so that it vectorises.
template <typename V>
inline V Log(const V& x) {
  const auto bits = ToBits(x);
  V k = BitsToWhole(bits >> 52) - 1023.0;
  V m = FromBits((bits & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL);  // [1, 2)
  const auto big = m > 1.41421356237309504880;
  m = Select(big, m * 0.5, m);
  k = Select(big, k + 1.0, k);
  const V f = m - 1.0;
  const V s = f / (2.0 + f);
  const V z = s * s;
  const V w = z * z;
  const V t1 = w * (3.999999999940941908e-01 + w * (2.222219843214978396e-01 + w * 1.531383769920937332e-01));
  const V t2 = z * (6.666666666666735130e-01 +
                    w * (2.857142874366239149e-01 + w * (1.818357216161805012e-01 + w * 1.479819860511658591e-01)));
  const V R = t2 + t1;
  const V hfsq = 0.5 * f * f;
  const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  return k * ln2_hi - ((hfsq - (s * (hfsq + R) + k * ln2_lo)) - f);
}

/// 2^n for an integral n in [-1000, 1000], exactly (the exponent bits set directly).
inline double Pow2(double n) {
  const auto bits = static_cast<std::uint64_t>(static_cast<std::int64_t>(n) + 1023) << 52;
  return std::bit_cast<double>(bits);
}
template <int N>
inline Lanes<N> Pow2(const Lanes<N>& n) {
  // (n + 1023) lands in the low mantissa bits of (n + 1023 + 2^52); shifted
  // to the exponent field it is the bit pattern of 2^n.
  Lanes<N> r;
  for (int g = 0; g < N / kVecWidth; ++g) {
    const LaneVec biased = n.v[g] + (1023.0 + 4503599627370496.0);
    LaneVecMask bits = (LaneVecMask)biased;
    bits = bits << 52;
    r.v[g] = (LaneVec)bits;
  }
  return r;
}

/// exp(y) - 1 for |y| <= 1 by its Taylor series to y^17 (error below 1e-16
/// relative), accurate also for tiny y; Estrin's scheme keeps the chain of
/// dependent multiplications short.
template <typename V>
inline V Expm1Small(const V& y) {
  // q(y) = sum_{j=0}^{16} y^j / (j + 1)!, exp(y) - 1 = y q(y).
  constexpr double c[17] = {1.0,
                            1.0 / 2.0,
                            1.0 / 6.0,
                            1.0 / 24.0,
                            1.0 / 120.0,
                            1.0 / 720.0,
                            1.0 / 5040.0,
                            1.0 / 40320.0,
                            1.0 / 362880.0,
                            1.0 / 3628800.0,
                            1.0 / 39916800.0,
                            1.0 / 479001600.0,
                            1.0 / 6227020800.0,
                            1.0 / 87178291200.0,
                            1.0 / 1307674368000.0,
                            1.0 / 20922789888000.0,
                            1.0 / 355687428096000.0};
  const V y2 = y * y;
  const V y4 = y2 * y2;
  const V y8 = y4 * y4;
  const V a0 = c[0] + c[1] * y, a1 = c[2] + c[3] * y, a2 = c[4] + c[5] * y, a3 = c[6] + c[7] * y;
  const V a4 = c[8] + c[9] * y, a5 = c[10] + c[11] * y, a6 = c[12] + c[13] * y, a7 = c[14] + c[15] * y;
  const V b0 = a0 + a1 * y2, b1 = a2 + a3 * y2, b2 = a4 + a5 * y2, b3 = a6 + a7 * y2;
  const V d0 = b0 + b1 * y4, d1 = b2 + b3 * y4;
  const V q = (d0 + d1 * y8) + c[16] * (y8 * y8);
  return y * q;
}

/// exp(y) for 0 <= y <= 40: y = n ln2 + r, |r| <= ln2 / 2, exp(r) by its
/// Taylor series to r^13 (error below 1e-17), Estrin's scheme.
template <typename V>
inline V ExpPositive(const V& y) {
  const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  const V n = RoundNearest(y * 1.44269504088896338700e+00);
  const V r = (y - n * ln2_hi) - n * ln2_lo;
  constexpr double c[14] = {1.0,
                            1.0,
                            1.0 / 2.0,
                            1.0 / 6.0,
                            1.0 / 24.0,
                            1.0 / 120.0,
                            1.0 / 720.0,
                            1.0 / 5040.0,
                            1.0 / 40320.0,
                            1.0 / 362880.0,
                            1.0 / 3628800.0,
                            1.0 / 39916800.0,
                            1.0 / 479001600.0,
                            1.0 / 6227020800.0};
  const V r2 = r * r;
  const V r4 = r2 * r2;
  const V r8 = r4 * r4;
  const V a0 = c[0] + c[1] * r, a1 = c[2] + c[3] * r, a2 = c[4] + c[5] * r, a3 = c[6] + c[7] * r;
  const V a4 = c[8] + c[9] * r, a5 = c[10] + c[11] * r, a6 = c[12] + c[13] * r;
  const V b0 = a0 + a1 * r2, b1 = a2 + a3 * r2, b2 = a4 + a5 * r2;
  const V e = (b0 + b1 * r4) + (b2 + a6 * r4) * r8;
  return e * Pow2(n);
}

/// tanh for |x| < 0.625: x + x^3 P(x^2) / Q(x^2) (Cephes' rational
/// approximation, relative error about 1e-16).
template <typename V>
inline V TanhSmall(const V& x) {
  const V z = x * x;
  const V p = (-9.64399179425052238628e-1 * z + -9.92877231001918586564e1) * z + -1.61468768441708447952e3;
  const V q = ((z + 1.12811678491632931402e2) * z + 2.23548839060100448583e3) * z + 4.84406305325125486048e3;
  return x + x * z * (p / q);
}

/// Whether a condition holds in every lane (a plain bool for scalars).
inline bool AllLanes(bool m) { return m; }
template <int N>
inline bool AllLanes(const LaneMask<N>& m) {
  long long all = -1;
  for (int g = 0; g < N / kVecWidth; ++g)
    for (int k = 0; k < kVecWidth; ++k) all &= m.m[g][k];
  return all != 0;
}

/// tanh, accurate to a few ulp and branch-free so that it vectorises:
/// TanhSmall for |x| < 0.625, else sign(x) (1 - 2 / (exp(2|x|) + 1)), which
/// is exactly +-1 in double from |x| = 20 on. Where every lane is beyond 20,
/// or every lane is below 0.625, the other branch is skipped: the result is
/// the same, bit for bit (a smooth Coulomb law at speed sits beyond 20 most
/// of the time). The scalar overload takes the same path with a branch.
inline double Tanh(double x) {
  const double ax = std::abs(x);
  if (ax < 0.625) return TanhSmall(x);
  const double t = 1.0 - 2.0 / (ExpPositive(2.0 * (20.0 < ax ? 20.0 : ax)) + 1.0);  // tanh(20) is 1 in double
  return x < 0.0 ? -t : t;
}
template <typename V>
inline V Tanh(const V& x) {
  const V ax = Abs(x);
  const auto small = ax < 0.625;
  V t;
  if (AllLanes(ax >= 20.0)) {
    t = V(1.0);
  } else if (AllLanes(small)) {
    t = TanhSmall(ax);
  } else {
    const V low = TanhSmall(Min(ax, V(0.625)));
    const V high = 1.0 - 2.0 / (ExpPositive(2.0 * Clamp(ax, V(0.625), V(20.0))) + 1.0);
    t = Select(small, low, high);
  }
  return Select(x < 0.0, -t, t);
}

}  // namespace asmc
