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

#include <array>

#include "core/lanes.h"
#include "core/law.h"

namespace asmc {

struct AsmcLaw {
  static constexpr std::array<const char*, 2> kNames = {"asmc", "asmc-projected"};

  std::array<double, 2> gamma{3.0, 4.0};      ///< adaptation rate [1/m] (eq. 36)
  std::array<double, 2> epsilon{0.02, 0.02};  ///< adaptation threshold on |s| [m/s] (eq. 36)
  std::array<double, 2> k_min{10.0, 20.0};    ///< K_min [m/s^2] (eq. 37)
  std::array<double, 2> k_max{20.0, 25.0};    ///< K_max [m/s^2] (eq. 37)
  std::array<double, 2> k_init{15.0, 20.0};   ///< mu(0) [m/s^2]
  bool projected = false;                     ///< "asmc-projected": mu clamped too

  static constexpr LawParameter<AsmcLaw> kParameters[] = {
      {"gamma", "1/m", &AsmcLaw::gamma, ParamSign::kNonNegative, 0.0, 50.0, ParamScale::kLinear},
      {"epsilon", "m/s", &AsmcLaw::epsilon, ParamSign::kPositive, 0.002, 0.1, ParamScale::kLog},
      {"k_min", "m/s^2", &AsmcLaw::k_min, ParamSign::kNonNegative, 1.0, 40.0, ParamScale::kLinear},
      {"k_max", "m/s^2", &AsmcLaw::k_max, ParamSign::kNonNegative, 2.0, 60.0, ParamScale::kLinear,
       ParamOrder::kAbove, "k_min"},
      {"k_init", "m/s^2", &AsmcLaw::k_init, ParamSign::kAny, 0.0, 0.0, ParamScale::kLinear, ParamOrder::kBetween,
       "k_min", "k_max"},
  };

  void SetVariant(int index) { projected = index == 1; }

  template <typename V>
  struct State {
    V mu[2];  ///< adaptation variable of eq. 36 [m/s^2]
  };

  template <typename V>
  void Reset(State<V>& st) const {
    for (int i = 0; i < 2; ++i) st.mu[i] = V(projected ? Clamp(k_init[i], k_min[i], k_max[i]) : k_init[i]);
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
  /// mu += Ts gamma |s| sign(|s| - epsilon) (eq. 36, explicit Euler), clamped
  /// to [K_min, K_max] for the projected law.
  template <typename V, typename T>
  void Advance(State<V>& st, const V s[2], const V[2], const T& ts) const {
    for (int i = 0; i < 2; ++i) {
      const V as = Abs(s[i]);
      const V dir = Select(as > epsilon[i], V(1.0), Select(as < epsilon[i], V(-1.0), V(0.0)));
      V next = st.mu[i] + ts * gamma[i] * as * dir;
      if (projected) next = Clamp(next, V(k_min[i]), V(k_max[i]));
      st.mu[i] = next;
    }
  }
  bool Adapts() const { return true; }
  double GainFloor(int i) const { return k_min[i]; }
  double GainCeiling(int i) const { return k_max[i]; }
  /// The gain may adapt up to K_max.
  double LayerGain(int i, double) const { return k_max[i]; }
};

}  // namespace asmc
