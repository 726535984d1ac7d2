#pragma once
/// The adaptive super-twisting algorithm of Shtessel, Taleb and Plestan
/// (2012, "A novel adaptive-gain supertwisting sliding mode controller",
/// Automatica 48), per channel i:
///
///     us_i = -alpha_i |s_i|^(1/2) sw(s_i) + v_i,     v_i_dot = -beta_i sw(s_i)
///     alpha_i_dot = omega_i sign(|s_i| - mu_i),      beta_i = eps_i alpha_i
///
/// with alpha kept in [alpha_min, alpha_max] (the paper's floor alpha_m,
/// and a ceiling, as a drive has one), omega = alpha_rate, mu =
/// ast_threshold and eps = beta_ratio (the paper's beta = 2 eps alpha +
/// lambda + 4 eps^2 with lambda = eps^2 = 0 to first order). Advanced by one
/// explicit Euler step of Ts per control step; v starts at 0. With
/// alpha_rate = 0, alpha_init = alpha and beta_ratio = beta / alpha it is the
/// fixed-gain super-twisting law.

#include <algorithm>
#include <array>
#include <cmath>

#include "core/lanes.h"
#include "core/law.h"
#include "core/law_super_twisting.h"

namespace asmc {

struct AdaptiveSuperTwistingLaw {
  static constexpr std::array<const char*, 1> kNames = {"adaptive-super-twisting"};
  /// Super-twisting at alpha_rate = 0 (tuning starts from its optimum).
  static constexpr const char* kContains = "super-twisting";
  static constexpr const char* kFamily = "super-twisting";  ///< the family's name in adaptation-map
  static constexpr std::array<bool, 1> kCompared = {true};

  std::array<double, 2> alpha_min{1.0, 1.0};        ///< floor of alpha [m^(1/2)/s^(3/2)]
  std::array<double, 2> alpha_max{15.0, 15.0};      ///< ceiling of alpha [m^(1/2)/s^(3/2)]
  std::array<double, 2> alpha_init{4.7, 4.7};       ///< alpha(0) [m^(1/2)/s^(3/2)]
  std::array<double, 2> alpha_rate{2.0, 2.0};       ///< omega [m^(1/2)/s^(5/2)]
  std::array<double, 2> ast_threshold{0.02, 0.02};  ///< mu, the threshold on |s| [m/s]
  std::array<double, 2> beta_ratio{2.34, 2.34};     ///< beta / alpha [m^(1/2)/s^(3/2)]

  static constexpr LawParameter<AdaptiveSuperTwistingLaw> kParameters[] = {
      {"alpha_min", "m^0.5/s^1.5", &AdaptiveSuperTwistingLaw::alpha_min, ParamSign::kPositive, 0.1, 20.0,
       ParamScale::kLog},
      // Beyond the fixed law's range (0.1-50), so that every super-twisting set lies strictly inside.
      {"alpha_max", "m^0.5/s^1.5", &AdaptiveSuperTwistingLaw::alpha_max, ParamSign::kPositive, 0.5, 60.0,
       ParamScale::kLog, ParamOrder::kAbove, "alpha_min"},
      {"alpha_init", "m^0.5/s^1.5", &AdaptiveSuperTwistingLaw::alpha_init, ParamSign::kAny, 0.0, 0.0,
       ParamScale::kLinear, ParamOrder::kBetween, "alpha_min", "alpha_max"},
      {"alpha_rate", "m^0.5/s^2.5", &AdaptiveSuperTwistingLaw::alpha_rate, ParamSign::kNonNegative, 0.0,
       100.0, ParamScale::kLinear},
      {"ast_threshold", "m/s", &AdaptiveSuperTwistingLaw::ast_threshold, ParamSign::kPositive, 0.002, 0.5,
       ParamScale::kLog},
      // Wide enough for beta / alpha of every super-twisting set the search can reach.
      {"beta_ratio", "m^0.5/s^1.5", &AdaptiveSuperTwistingLaw::beta_ratio, ParamSign::kPositive, 0.002,
       5000.0, ParamScale::kLog},
  };

  void SetVariant(int) {}

  template <typename V>
  struct State {
    V alpha[2];  ///< the adapted k1 [m^(1/2)/s^(3/2)]
    V v[2];      ///< the integral term [m/s^2]
  };

  template <typename V>
  void Reset(State<V>& st) const {
    for (int i = 0; i < 2; ++i) {
      st.alpha[i] = V(Clamp(alpha_init[i], alpha_min[i], alpha_max[i]));
      st.v[i] = V(0.0);
    }
  }
  /// The reported gain is alpha (k1).
  template <typename V>
  void Gain(const State<V>& st, V k[2]) const {
    for (int i = 0; i < 2; ++i) k[i] = st.alpha[i];
  }
  template <typename V>
  void Term(const State<V>& st, const V k[2], const V s[2], const V sw[2], V us[2]) const {
    for (int i = 0; i < 2; ++i) us[i] = st.v[i] - k[i] * Sqrt(Abs(s[i])) * sw[i];
  }
  template <typename V, typename T>
  void Advance(State<V>& st, const V s[2], const V sw[2], const T& ts) const {
    for (int i = 0; i < 2; ++i) {
      st.v[i] = st.v[i] - ts * beta_ratio[i] * st.alpha[i] * sw[i];
      const V gap = Abs(s[i]) - ast_threshold[i];
      const V dir = Select(gap > 0.0, V(1.0), Select(gap < 0.0, V(-1.0), V(0.0)));
      st.alpha[i] = Clamp(st.alpha[i] + ts * alpha_rate[i] * dir, V(alpha_min[i]), V(alpha_max[i]));
    }
  }
  bool Adapts() const { return true; }
  double GainFloor(int i) const { return alpha_min[i]; }
  double GainCeiling(int i) const { return alpha_max[i]; }
  /// As super-twisting's, at the ceiling: k_top = 1.5 alpha_max sqrt(w);
  /// at alpha_init when alpha does not move.
  double LayerGain(int i, double width) const {
    const double top = alpha_rate[i] == 0.0 ? Clamp(alpha_init[i], alpha_min[i], alpha_max[i]) : alpha_max[i];
    return 1.5 * top * std::sqrt(width);
  }
  /// Becomes the super-twisting law it contains (kContains): alpha stays at
  /// alpha_init = alpha, `gap` inside its bounds, and beta / alpha is the
  /// fixed law's.
  void Embed(const SuperTwistingLaw& sta, double gap) {
    for (int i = 0; i < 2; ++i) {
      alpha_rate[i] = 0.0;
      alpha_max[i] = sta.alpha[i] + gap;
      alpha_min[i] = std::max(1e-3, sta.alpha[i] - gap);
      alpha_init[i] = sta.alpha[i];
      beta_ratio[i] = sta.beta[i] / sta.alpha[i];
    }
  }
};

}  // namespace asmc
