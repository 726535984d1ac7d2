#pragma once
/// Adaptive sliding mode control with Plestan's gain law (Plestan et al.
/// 2010, paper eqs. 35-37), per channel i:
///
///     us_i = -k_i sw(s_i),       k_i = clamp(mu_i, K_min,i, K_max,i)
///     mu_i_dot = gamma_i |s_i| sign(|s_i| - epsilon_i),   mu_i(0) = k_init,i
///
/// advanced by one explicit Euler step of Ts per control step. The paper
/// leaves mu unbounded ("asmc"); "asmc-projected" also clamps mu to
/// [K_min, K_max] after each update and at the start.
///
/// Two variants adapt on what survives measurement noise (docs/model.md,
/// "Adaptation under noise"); both keep mu in [K_min, K_max]:
///
/// "asmc-filtered" runs Plestan's law on a low-pass filtered |s|,
///     sigma_i += Ts / (T_f + Ts) (|s_i| - sigma_i)          (backward Euler, T_f = s_filter)
///     mu_i_dot = gamma_i sigma_i sign(sigma_i - epsilon_i),
/// so that white noise on s, which lifts |s| but averages out of sigma only
/// to its mean, winds mu up only when that mean passes epsilon; a lasting
/// disturbance lifts sigma and still raises the gain.
///
/// "asmc-equivalent" is the equivalent-control adaptation of Utkin and
/// Poznyak (2013): the switching term k sw(s) averaged by the same filter
/// estimates the equivalent control u_eq, the part of the switching term
/// the disturbance needs, and the gain tracks it with a margin,
///     ueq_i += Ts / (T_f + Ts) (k_i sw(s_i) - ueq_i)
///     mu_i_dot = -rho_i sign(mu_i - |ueq_i| / alpha_i - margin_i)
/// with rho = ueq_rate, alpha = ueq_ratio in (0, 1) and margin = ueq_margin.
/// Noise flips sw(s) but leaves its average near what the disturbance
/// needs, so the gain follows the disturbance and not the noise.

#include <algorithm>
#include <array>

#include "core/lanes.h"
#include "core/law.h"
#include "core/law_smc.h"

namespace asmc {

struct AsmcLaw {
  static constexpr std::array<const char*, 4> kNames = {"asmc", "asmc-projected", "asmc-filtered",
                                                        "asmc-equivalent"};
  /// Every variant is fixed-gain SMC at gamma = 0 (tuning starts from its
  /// optimum, tuning/candidates.h).
  static constexpr const char* kContains = "smc";
  static constexpr const char* kFamily = "ASMC";  ///< the family's name in adaptation-map
  /// asmc-projected is asmc until mu leaves its bounds, which the tuned
  /// sets avoid: `tune --controller auto` leaves it out.
  static constexpr std::array<bool, 4> kCompared = {true, false, true, true};
  enum Variant : int { kPaper = 0, kProjected = 1, kFiltered = 2, kEquivalent = 3 };

  std::array<double, 2> gamma{3.0, 4.0};      ///< adaptation rate [1/m] (eq. 36)
  std::array<double, 2> epsilon{0.02, 0.02};  ///< adaptation threshold on |s| [m/s] (eq. 36)
  std::array<double, 2> k_min{10.0, 20.0};    ///< K_min [m/s^2] (eq. 37)
  std::array<double, 2> k_max{20.0, 25.0};    ///< K_max [m/s^2] (eq. 37)
  std::array<double, 2> k_init{15.0, 20.0};   ///< mu(0) [m/s^2]
  std::array<double, 2> s_filter{0.05, 0.05};    ///< T_f, the filter's time constant [s]
  std::array<double, 2> ueq_rate{20.0, 20.0};    ///< rho, the gain's rate [m/s^3]
  std::array<double, 2> ueq_margin{1.0, 1.0};    ///< the gain above |u_eq| / alpha [m/s^2]
  std::array<double, 2> ueq_ratio{0.9, 0.9};     ///< alpha in (0, 1) [-]
  int variant = kPaper;
  bool projected = false;  ///< mu is clamped to [K_min, K_max] (every variant but "asmc")

  static constexpr unsigned kPlestan = 0b0111u, kAll = 0b1111u, kFilter = 0b1100u, kUeq = 0b1000u;
  static constexpr LawParameter<AsmcLaw> kParameters[] = {
      {"gamma", "1/m", &AsmcLaw::gamma, ParamSign::kNonNegative, 0.0, 50.0, ParamScale::kLinear, ParamOrder::kNone,
       nullptr, nullptr, kPlestan},
      {"epsilon", "m/s", &AsmcLaw::epsilon, ParamSign::kPositive, 0.002, 0.1, ParamScale::kLog, ParamOrder::kNone,
       nullptr, nullptr, kPlestan},
      {"k_min", "m/s^2", &AsmcLaw::k_min, ParamSign::kNonNegative, 1.0, 40.0, ParamScale::kLinear},
      // Beyond the fixed gain's range (1-60), so that every SMC set lies strictly inside [k_min, k_max].
      {"k_max", "m/s^2", &AsmcLaw::k_max, ParamSign::kNonNegative, 2.0, 80.0, ParamScale::kLinear,
       ParamOrder::kAbove, "k_min"},
      {"k_init", "m/s^2", &AsmcLaw::k_init, ParamSign::kAny, 0.0, 0.0, ParamScale::kLinear, ParamOrder::kBetween,
       "k_min", "k_max"},
      {"s_filter", "s", &AsmcLaw::s_filter, ParamSign::kPositive, 0.005, 2.0, ParamScale::kLog, ParamOrder::kNone,
       nullptr, nullptr, kFilter},
      // Linear from 0, so that the fixed-gain law (rate 0) is a point of the search.
      {"ueq_rate", "m/s^3", &AsmcLaw::ueq_rate, ParamSign::kNonNegative, 0.0, 200.0, ParamScale::kLinear,
       ParamOrder::kNone, nullptr, nullptr, kUeq},
      {"ueq_margin", "m/s^2", &AsmcLaw::ueq_margin, ParamSign::kNonNegative, 0.05, 20.0, ParamScale::kLog,
       ParamOrder::kNone, nullptr, nullptr, kUeq},
      {"ueq_ratio", "-", &AsmcLaw::ueq_ratio, ParamSign::kPositive, 0.5, 0.99, ParamScale::kLinear, ParamOrder::kNone,
       nullptr, nullptr, kUeq},
  };

  void SetVariant(int index) {
    variant = index;
    projected = index != kPaper;
  }

  template <typename V>
  struct State {
    V mu[2];      ///< adaptation variable of eq. 36 [m/s^2]
    V filter[2];  ///< the filtered |s| [m/s] or u_eq [m/s^2] of the variants
  };

  template <typename V>
  void Reset(State<V>& st) const {
    for (int i = 0; i < 2; ++i) {
      st.mu[i] = V(projected ? Clamp(k_init[i], k_min[i], k_max[i]) : k_init[i]);
      st.filter[i] = V(0.0);
    }
  }
  /// k = clamp(mu, K_min, K_max) (eq. 37).
  template <typename V>
  void Gain(const State<V>& st, V k[2]) const {
    for (int i = 0; i < 2; ++i) k[i] = Clamp(st.mu[i], V(k_min[i]), V(k_max[i]));
  }
  template <typename V>
  void Term(const State<V>&, const V k[2], const V[2], const V sw[2], V us[2]) const {
    for (int i = 0; i < 2; ++i) us[i] = -(k[i] * sw[i]);
  }
  /// One explicit Euler step of the variant's gain law; mu clamped to
  /// [K_min, K_max] for every variant but the paper's.
  template <typename V, typename T>
  void Advance(State<V>& st, const V s[2], const V sw[2], const T& ts) const {
    for (int i = 0; i < 2; ++i) {
      const V as = Abs(s[i]);
      V next;
      if (variant == kEquivalent) {
        const V k = Clamp(st.mu[i], V(k_min[i]), V(k_max[i]));
        const V blend = ts / (s_filter[i] + ts);
        st.filter[i] = st.filter[i] + blend * (k * sw[i] - st.filter[i]);
        const V delta = st.mu[i] - Abs(st.filter[i]) * (1.0 / ueq_ratio[i]) - ueq_margin[i];
        const V dir = Select(delta > 0.0, V(1.0), Select(delta < 0.0, V(-1.0), V(0.0)));
        next = st.mu[i] - ts * ueq_rate[i] * dir;
      } else if (variant == kFiltered) {
        const V blend = ts / (s_filter[i] + ts);
        st.filter[i] = st.filter[i] + blend * (as - st.filter[i]);
        const V f = st.filter[i];
        const V dir = Select(f > epsilon[i], V(1.0), Select(f < epsilon[i], V(-1.0), V(0.0)));
        next = st.mu[i] + ts * gamma[i] * f * dir;
      } else {
        const V dir = Select(as > epsilon[i], V(1.0), Select(as < epsilon[i], V(-1.0), V(0.0)));
        next = st.mu[i] + ts * gamma[i] * as * dir;
      }
      if (projected) next = Clamp(next, V(k_min[i]), V(k_max[i]));
      st.mu[i] = next;
    }
  }
  bool Adapts() const { return true; }
  double GainFloor(int i) const { return k_min[i]; }
  double GainCeiling(int i) const { return k_max[i]; }
  /// The gain may adapt up to K_max; a law whose rate is 0 keeps k_init.
  double LayerGain(int i, double) const {
    const bool still = variant == kEquivalent ? ueq_rate[i] == 0.0 : gamma[i] == 0.0;
    return still ? Clamp(k_init[i], k_min[i], k_max[i]) : k_max[i];
  }
  /// Becomes the fixed-gain law `smc` it contains (kContains): mu stays at
  /// k_init = k, strictly inside [k_min, k_max] (never "pinned" at a bound),
  /// `gap` on each side, with no adaptation.
  void Embed(const SmcLaw& smc, double gap) {
    for (int i = 0; i < 2; ++i) {
      gamma[i] = 0.0;
      ueq_rate[i] = 0.0;
      k_max[i] = smc.k[i] + gap;
      k_min[i] = std::max(0.0, smc.k[i] - gap);
      k_init[i] = smc.k[i];
    }
  }
};

}  // namespace asmc
