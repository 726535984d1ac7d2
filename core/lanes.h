#pragma once
/// Lock-step lanes: N values that go through the same arithmetic, one per
/// ensemble member, stored side by side (structure of arrays) so that each
/// operator is a fixed-size loop the compiler turns into vector
/// instructions. The step math of the simulator is written once, as
/// templates on the value type V, and instantiated with V = double (one
/// run) and V = Lanes<N, W> (N members in lock-step). Every operation on a
/// lane is the same IEEE operation as on a double, so a member's result
/// does not depend on which path ran it.

#include <immintrin.h>

#include <bit>
#include <cmath>
#include <cstdint>

namespace asmc {

/// The vector registers of the lanes: W doubles (or 64-bit integers) in one
/// GCC vector extension. W = 4 (32 bytes) is one AVX2 register, which the
/// x86-64 baseline splits into two SSE2 registers; W = 8 (64 bytes) is one
/// AVX-512 register, which only the AVX-512 build of the batch uses
/// (docs/simd.md).
template <int W>
struct LaneVecOf {
  static_assert(W == 4 || W == 8, "vectors of 4 or 8 doubles");
  typedef double D __attribute__((vector_size(8 * W)));
  typedef long long M __attribute__((vector_size(8 * W)));
  typedef unsigned long long U __attribute__((vector_size(8 * W)));
};
/// The broadcasts, comparisons, mask logic and selects of 8-double vectors,
/// each in a function of its own compiled for AVX-512. GCC 12 builds these
/// in the form the target of the function that holds them asks for; in a
/// function compiled for the x86-64 baseline, which has no 64-byte vectors,
/// that form survives inlining into an AVX-512 function as one scalar
/// operation per element (2237 `vucomisd` in the AVX-512 loop, and eight
/// masked inserts for each broadcast constant). Written here, `flatten`
/// inlines them into that loop (core/batch_lanes_avx512.cc) as single
/// instructions. Only that loop uses 8-double vectors, and only on a CPU
/// with these instruction sets.
#define ASMC_LANES_AVX512 __attribute__((target("avx512f,avx512dq,avx512vl,avx512bw")))
namespace lanes512 {
using D = LaneVecOf<8>::D;
using B = LaneVecOf<8>::M;
using U = LaneVecOf<8>::U;
ASMC_LANES_AVX512 inline void Broadcast(D* r, double x) { *r = (D)_mm512_set1_pd(x); }
ASMC_LANES_AVX512 inline void Broadcast(B* r, long long x) { *r = (B)_mm512_set1_epi64(x); }
ASMC_LANES_AVX512 inline void Broadcast(U* r, unsigned long long x) {
  *r = (U)_mm512_set1_epi64(static_cast<long long>(x));
}
#define ASMC_LANES512_COMPARE(name, op) \
  ASMC_LANES_AVX512 inline void name(B* r, const D& a, const D& b) { *r = a op b; }
ASMC_LANES512_COMPARE(Less, <)
ASMC_LANES512_COMPARE(LessEqual, <=)
ASMC_LANES512_COMPARE(Greater, >)
ASMC_LANES512_COMPARE(GreaterEqual, >=)
ASMC_LANES512_COMPARE(Equal, ==)
#undef ASMC_LANES512_COMPARE
ASMC_LANES_AVX512 inline void And(B* r, const B& a, const B& b) { *r = a & b; }
ASMC_LANES_AVX512 inline void Or(B* r, const B& a, const B& b) { *r = a | b; }
ASMC_LANES_AVX512 inline void Not(B* r, const B& a) { *r = ~a; }
ASMC_LANES_AVX512 inline void Select(D* r, const B& c, const D& a, const D& b) { *r = c ? a : b; }
/// Whether any, or every, element of a mask is set.
ASMC_LANES_AVX512 inline bool Any(const B& m) { return _mm512_test_epi64_mask((__m512i)m, (__m512i)m) != 0; }
ASMC_LANES_AVX512 inline bool All(const B& m) {
  return _mm512_test_epi64_mask((__m512i)m, (__m512i)m) == 0xff;
}
}  // namespace lanes512

/// Sets every element of a vector of 4 or 8 to x (for doubles, -0.0 stays
/// -0.0). Through a pointer: returning a vector by value changes the ABI
/// without AVX (-Wpsabi).
template <typename Vec, typename T>
inline void Broadcast(Vec* r, T x) {
  if constexpr (sizeof(Vec) == 64)
    lanes512::Broadcast(r, x);
  else
    *r = Vec{x, x, x, x};
}
/// The width every build can run.
inline constexpr int kVecWidth = 4;

/// N lanes of a condition, in vectors of W: all bits set where it holds.
template <int N, int W = kVecWidth>
struct LaneMask {
  static_assert(N % W == 0, "lanes come in whole vectors");
  using Vec = typename LaneVecOf<W>::M;
  static constexpr int kGroups = N / W;
  Vec m[kGroups];
  long long operator[](int l) const { return m[l / W][l % W]; }
  void Set(int l, bool on) { m[l / W][l % W] = on ? -1 : 0; }
};

/// N doubles side by side, in vectors of W.
template <int N, int W = kVecWidth>
struct Lanes {
  static_assert(N % W == 0, "lanes come in whole vectors");
  using Vec = typename LaneVecOf<W>::D;
  static constexpr int kGroups = N / W;
  Vec v[kGroups];
  Lanes() = default;
  Lanes(double x) {  // NOLINT: broadcast a constant to every lane
    for (int g = 0; g < kGroups; ++g) Broadcast(&v[g], x);
  }
  double operator[](int l) const { return v[l / W][l % W]; }
  void Set(int l, double x) { v[l / W][l % W] = x; }
};

/// N unsigned 64-bit integers side by side (hashes of the noise stream, bit
/// patterns), in vectors of W, for counter-based noise.
template <int N, int W = kVecWidth>
struct ULanes {
  static_assert(N % W == 0, "lanes come in whole vectors");
  using Vec = typename LaneVecOf<W>::U;
  static constexpr int kGroups = N / W;
  Vec v[kGroups];
  ULanes() = default;
  ULanes(unsigned long long x) {  // NOLINT: broadcast a constant to every lane
    for (int g = 0; g < kGroups; ++g) Broadcast(&v[g], x);
  }
  unsigned long long operator[](int l) const { return v[l / W][l % W]; }
  void Set(int l, unsigned long long x) { v[l / W][l % W] = x; }
};

#define ASMC_ULANE_BINARY(op)                                                     \
  template <int N, int W>                                                         \
  inline ULanes<N, W> operator op(const ULanes<N, W>& a, const ULanes<N, W>& b) { \
    ULanes<N, W> r;                                                               \
    for (int g = 0; g < N / W; ++g) r.v[g] = a.v[g] op b.v[g];                    \
    return r;                                                                     \
  }                                                                               \
  template <int N, int W>                                                         \
  inline ULanes<N, W> operator op(const ULanes<N, W>& a, unsigned long long b) {  \
    return a op ULanes<N, W>(b);                                                  \
  }
ASMC_ULANE_BINARY(+)
ASMC_ULANE_BINARY(-)
ASMC_ULANE_BINARY(*)
ASMC_ULANE_BINARY(^)
ASMC_ULANE_BINARY(|)
ASMC_ULANE_BINARY(&)
#undef ASMC_ULANE_BINARY
template <int N, int W>
inline ULanes<N, W> operator>>(const ULanes<N, W>& a, int k) {
  ULanes<N, W> r;
  for (int g = 0; g < N / W; ++g) r.v[g] = a.v[g] >> k;
  return r;
}
template <int N, int W>
inline ULanes<N, W> operator<<(const ULanes<N, W>& a, int k) {
  ULanes<N, W> r;
  for (int g = 0; g < N / W; ++g) r.v[g] = a.v[g] << k;
  return r;
}

#define ASMC_LANE_BINARY(op)                                                   \
  template <int N, int W>                                                      \
  inline Lanes<N, W> operator op(const Lanes<N, W>& a, const Lanes<N, W>& b) { \
    Lanes<N, W> r;                                                             \
    for (int g = 0; g < N / W; ++g) r.v[g] = a.v[g] op b.v[g];                 \
    return r;                                                                  \
  }                                                                            \
  template <int N, int W>                                                      \
  inline Lanes<N, W> operator op(const Lanes<N, W>& a, double b) {             \
    return a op Lanes<N, W>(b);                                                \
  }                                                                            \
  template <int N, int W>                                                      \
  inline Lanes<N, W> operator op(double a, const Lanes<N, W>& b) {             \
    return Lanes<N, W>(a) op b;                                                \
  }                                                                            \
  template <int N, int W>                                                      \
  inline Lanes<N, W>& operator op##=(Lanes<N, W>& a, const Lanes<N, W>& b) {   \
    a = a op b;                                                                \
    return a;                                                                  \
  }
ASMC_LANE_BINARY(+)
ASMC_LANE_BINARY(-)
ASMC_LANE_BINARY(*)
ASMC_LANE_BINARY(/)
#undef ASMC_LANE_BINARY

template <int N, int W>
inline Lanes<N, W> operator-(const Lanes<N, W>& a) {
  Lanes<N, W> r;
  for (int g = 0; g < N / W; ++g) r.v[g] = -a.v[g];
  return r;
}

#define ASMC_LANE_COMPARE(op, name)                                               \
  template <int N, int W>                                                         \
  inline LaneMask<N, W> operator op(const Lanes<N, W>& a, const Lanes<N, W>& b) { \
    LaneMask<N, W> r;                                                             \
    for (int g = 0; g < N / W; ++g) {                                             \
      if constexpr (W == 8)                                                       \
        lanes512::name(&r.m[g], a.v[g], b.v[g]);                                  \
      else                                                                        \
        r.m[g] = a.v[g] op b.v[g];                                                \
    }                                                                             \
    return r;                                                                     \
  }                                                                               \
  template <int N, int W>                                                         \
  inline LaneMask<N, W> operator op(const Lanes<N, W>& a, double b) {             \
    return a op Lanes<N, W>(b);                                                   \
  }
ASMC_LANE_COMPARE(<, Less)
ASMC_LANE_COMPARE(<=, LessEqual)
ASMC_LANE_COMPARE(>, Greater)
ASMC_LANE_COMPARE(>=, GreaterEqual)
ASMC_LANE_COMPARE(==, Equal)
#undef ASMC_LANE_COMPARE

template <int N, int W>
inline LaneMask<N, W> operator&&(const LaneMask<N, W>& a, const LaneMask<N, W>& b) {
  LaneMask<N, W> r;
  for (int g = 0; g < N / W; ++g) {
    if constexpr (W == 8)
      lanes512::And(&r.m[g], a.m[g], b.m[g]);
    else
      r.m[g] = a.m[g] & b.m[g];
  }
  return r;
}
template <int N, int W>
inline LaneMask<N, W> operator||(const LaneMask<N, W>& a, const LaneMask<N, W>& b) {
  LaneMask<N, W> r;
  for (int g = 0; g < N / W; ++g) {
    if constexpr (W == 8)
      lanes512::Or(&r.m[g], a.m[g], b.m[g]);
    else
      r.m[g] = a.m[g] | b.m[g];
  }
  return r;
}
template <int N, int W>
inline LaneMask<N, W> operator!(const LaneMask<N, W>& a) {
  LaneMask<N, W> r;
  for (int g = 0; g < N / W; ++g) {
    if constexpr (W == 8)
      lanes512::Not(&r.m[g], a.m[g]);
    else
      r.m[g] = ~a.m[g];
  }
  return r;
}

/// cond ? a : b, lane by lane (a plain conditional for scalars).
template <typename T>
inline T Select(bool cond, const T& a, const T& b) {
  return cond ? a : b;
}
template <int N, int W>
inline Lanes<N, W> Select(const LaneMask<N, W>& c, const Lanes<N, W>& a, const Lanes<N, W>& b) {
  Lanes<N, W> r;
  for (int g = 0; g < N / W; ++g) {
    if constexpr (W == 8)
      lanes512::Select(&r.v[g], c.m[g], a.v[g], b.v[g]);
    else
      r.v[g] = c.m[g] ? a.v[g] : b.v[g];
  }
  return r;
}

inline double Abs(double x) { return std::abs(x); }
template <int N, int W>
inline Lanes<N, W> Abs(const Lanes<N, W>& a) {
  Lanes<N, W> r;
  using D = typename LaneVecOf<W>::D;
  using B = typename LaneVecOf<W>::M;
  B no_sign;
  Broadcast(&no_sign, 0x7fffffffffffffffLL);
  for (int g = 0; g < N / W; ++g) r.v[g] = (D)((B)a.v[g] & no_sign);
  return r;
}
inline double Sqrt(double x) { return std::sqrt(x); }
template <int N, int W>
inline Lanes<N, W> Sqrt(const Lanes<N, W>& a) {
  Lanes<N, W> r;
  for (int g = 0; g < N / W; ++g)
    for (int k = 0; k < W; ++k) r.v[g][k] = std::sqrt(a.v[g][k]);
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
template <int N, int W>
inline LaneMask<N, W> IsFinite(const Lanes<N, W>& a) {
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
inline void SinCos(const V& x, V* s, V* c);
/// The same for one double. The quadrant is read from the low bits of kd:
/// below 2^51 in magnitude, kd's significand holds 2^51 + k, and
/// 2^51 + k = k (mod 4). The lanes read it the same way, with bit logic
/// (below). One case per quadrant, so that each path only copies and
/// negates SSE registers: with two selects GCC swapped sin and cos through a
/// general register, a round trip on the step's critical path.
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
template <int N, int W>
struct BitsType<Lanes<N, W>> {
  using type = ULanes<N, W>;
};
template <typename V>
using BitsOf = typename BitsType<V>::type;

inline std::uint64_t ToBits(double x) { return std::bit_cast<std::uint64_t>(x); }
inline double FromBits(std::uint64_t b) { return std::bit_cast<double>(b); }
template <int N, int W>
inline ULanes<N, W> ToBits(const Lanes<N, W>& a) {
  ULanes<N, W> r;
  for (int g = 0; g < N / W; ++g) r.v[g] = (typename LaneVecOf<W>::U)a.v[g];
  return r;
}
template <int N, int W>
inline Lanes<N, W> FromBits(const ULanes<N, W>& a) {
  Lanes<N, W> r;
  for (int g = 0; g < N / W; ++g) r.v[g] = (typename LaneVecOf<W>::D)a.v[g];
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

/// SinCos of lanes. The quadrant q = k mod 4 comes from the low bits of kd,
/// as for one double: where q is odd, sine and cosine swap (an exclusive or
/// of their bits under a mask); where q is 2 or 3 the sine's sign flips, and
/// where q is 1 or 2 the cosine's. The masks depend on kd alone, so they are
/// ready before the polynomials end; the quadrant in floating point (k / 4
/// rounded down, then compares and selects) had put about 20 dependent
/// operations after them.
template <typename V>
inline void SinCos(const V& x, V* s, V* c) {
  const V kd = x * kTwoOverPi + 6755399441055744.0;
  V k, sp, cp;
  SinCosKernel(x, kd, &k, &sp, &cp);
  using U = BitsOf<V>;
  const U q = ToBits(kd);
  const U odd = U(0ULL) - (q & 1ULL);  // every bit set where q is 1 or 3
  const U bs = ToBits(sp), bc = ToBits(cp);
  const U swap = (bs ^ bc) & odd;
  *s = FromBits(bs ^ swap ^ ((q & 2ULL) << 62));
  *c = FromBits(bc ^ swap ^ (((q + 1ULL) & 2ULL) << 62));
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
template <int N, int W>
inline Lanes<N, W> Pow2(const Lanes<N, W>& n) {
  // (n + 1023) lands in the low mantissa bits of (n + 1023 + 2^52); shifted
  // to the exponent field it is the bit pattern of 2^n.
  Lanes<N, W> r;
  for (int g = 0; g < N / W; ++g) {
    const typename LaneVecOf<W>::D biased = n.v[g] + (1023.0 + 4503599627370496.0);
    typename LaneVecOf<W>::M bits = (typename LaneVecOf<W>::M)biased;
    bits = bits << 52;
    r.v[g] = (typename LaneVecOf<W>::D)bits;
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
template <int N, int W>
inline bool AllLanes(const LaneMask<N, W>& m) {
  bool all = true;
  for (int g = 0; g < N / W; ++g) {
    if constexpr (W == 8) {
      all = all && lanes512::All(m.m[g]);
    } else {
      long long every = -1;
      for (int k = 0; k < W; ++k) every &= m.m[g][k];
      all = all && every != 0;
    }
  }
  return all;
}
/// Whether a condition holds in any lane (a plain bool for scalars).
inline bool AnyLane(bool m) { return m; }
template <int N, int W>
inline bool AnyLane(const LaneMask<N, W>& m) {
  bool any = false;
  for (int g = 0; g < N / W; ++g) {
    if constexpr (W == 8) {
      any = any || lanes512::Any(m.m[g]);
    } else {
      long long some = 0;
      for (int k = 0; k < W; ++k) some |= m.m[g][k];
      any = any || some != 0;
    }
  }
  return any;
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
