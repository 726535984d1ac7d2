#pragma once
/// The super-twisting algorithm, the standard second-order sliding mode
/// law (Levant 1993; gains as in Moreno and Osorio 2012), per channel i:
///
///     us_i = -k1_i |s_i|^(1/2) sw(s_i) + v_i,     v_i_dot = -k2_i sw(s_i)
///
/// with k1 = alpha [m^(1/2)/s^(3/2)] and k2 = beta [m/s^3]; v starts at 0
/// and is advanced by one explicit Euler step of Ts per control step. With
/// sw = sign the term is continuous in s (the discontinuity sits in v_dot);
/// for a disturbance whose rate is bounded by C, alpha = 1.5 sqrt(C) and
/// beta = 1.1 C are the usual start (the defaults take C = 10 m/s^3).

#include <array>

#include "core/lanes.h"
#include "core/law.h"

namespace asmc {

struct SuperTwistingLaw {
  static constexpr std::array<const char*, 1> kNames = {"super-twisting"};
  static constexpr const char* kContains = nullptr;
  static constexpr const char* kFamily = nullptr;
  static constexpr std::array<bool, 1> kCompared = {true};

  std::array<double, 2> alpha{4.7, 4.7};  ///< k1 [m^(1/2)/s^(3/2)]
  std::array<double, 2> beta{11.0, 11.0};  ///< k2 [m/s^3]

  static constexpr LawParameter<SuperTwistingLaw> kParameters[] = {
      {"alpha", "m^0.5/s^1.5", &SuperTwistingLaw::alpha, ParamSign::kPositive, 0.1, 50.0, ParamScale::kLog},
      {"beta", "m/s^3", &SuperTwistingLaw::beta, ParamSign::kPositive, 0.1, 500.0, ParamScale::kLog},
  };

  void SetVariant(int) {}

  template <typename V>
  struct State {
    V v[2];  ///< the integral term [m/s^2]
  };

  template <typename V>
  void Reset(State<V>& st) const {
    st.v[0] = V(0.0);
    st.v[1] = V(0.0);
  }
  /// The reported gain is k1.
  template <typename V>
  void Gain(const State<V>&, V k[2]) const {
    k[0] = V(alpha[0]);
    k[1] = V(alpha[1]);
  }
  template <typename V>
  void Term(const State<V>& st, const V k[2], const V s[2], const V sw[2], V us[2]) const {
    for (int i = 0; i < 2; ++i) us[i] = st.v[i] - k[i] * Sqrt(Abs(s[i])) * sw[i];
  }
  template <typename V, typename T>
  void Advance(State<V>& st, const V[2], const V sw[2], const T& ts) const {
    for (int i = 0; i < 2; ++i) st.v[i] = st.v[i] - ts * beta[i] * sw[i];
  }
  bool Adapts() const { return false; }
  double GainFloor(int i) const { return alpha[i]; }
  double GainCeiling(int i) const { return alpha[i]; }
  /// Inside the layer the term is alpha |s|^(1/2) s / w, of slope
  /// 1.5 alpha sqrt(w) / w at its edge: k_top = 1.5 alpha sqrt(w).
  double LayerGain(int i, double width) const { return 1.5 * alpha[i] * std::sqrt(width); }
};

}  // namespace asmc
