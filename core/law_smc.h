#pragma once
/// Classic sliding mode control with a fixed gain per channel:
///
///     us_i = -k_i sw(s_i)
///
/// the baseline the adaptive laws are compared with.

#include <array>

#include "core/law.h"

namespace asmc {

struct SmcLaw {
  static constexpr std::array<const char*, 1> kNames = {"smc"};
  static constexpr const char* kContains = nullptr;
  static constexpr const char* kFamily = nullptr;
  static constexpr std::array<bool, 1> kCompared = {true};

  std::array<double, 2> k{20.0, 25.0};  ///< fixed switching gains [m/s^2]

  static constexpr LawParameter<SmcLaw> kParameters[] = {
      {"k", "m/s^2", &SmcLaw::k, ParamSign::kNonNegative, 1.0, 60.0, ParamScale::kLinear},
  };

  void SetVariant(int) {}

  template <typename V>
  struct State {};

  template <typename V>
  void Reset(State<V>&) const {}
  template <typename V>
  void Gain(const State<V>&, V out[2]) const {
    out[0] = V(k[0]);
    out[1] = V(k[1]);
  }
  template <typename V>
  void Term(const State<V>&, const V gain[2], const V[2], const V sw[2], V us[2]) const {
    for (int i = 0; i < 2; ++i) us[i] = -(gain[i] * sw[i]);
  }
  template <typename V, typename T>
  void Advance(State<V>&, const V[2], const V[2], const T&) const {}
  bool Adapts() const { return false; }
  double GainFloor(int i) const { return k[i]; }
  double GainCeiling(int i) const { return k[i]; }
  double LayerGain(int i, double) const { return k[i]; }
};

}  // namespace asmc
