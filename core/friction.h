#pragma once
/// Wheel friction models. The friction torque of wheel i is
///
///     tau_f,i(omega) = F_v,i omega + level_i(omega) + tau_offset,i
///
/// (docs/equations.md eq. 25 with an offset), where the viscous F_v, the Coulomb
/// level F_s and the offset are every model's, and `level` is the model's
/// own Coulomb-type law. A model is a struct templated on the value type T
/// (double, lanes, Ceres Jets) with
///   static constexpr const char* kName
///   static constexpr std::array<FrictionParameter<M<double>>, N> Parameters()
///   T Level(int wheel, const T& fs, const T& omega) const
///   template <A, B, F> static void Zip(A&, B&, F)   -- its per-wheel values, pairwise
/// and `Friction<T>` below holds one of them. The plant, the controller's
/// compensation, the lock-step lanes and identification's residuals all
/// call FrictionTorque (core/dynamics.h), so they agree by construction.

#include <array>
#include <concepts>
#include <cmath>
#include <string>
#include <tuple>
#include <type_traits>
#include <variant>

#include "core/lanes.h"
#include "core/visit.h"

namespace asmc {

/// The type of a known constant (a radius, a width) in arithmetic on T: T
/// itself for doubles and lanes. Automatic differentiation specialises it
/// to the Jet's scalar (identification/jet_constant.h), so that a constant
/// carries no derivative part and costs a scalar product, not a Jet one.
template <typename T>
struct ConstantOf {
  using type = T;
};
template <typename T>
using Constant = typename ConstantOf<T>::type;

/// Sign with sign(0) = 0, for scalars, Ceres Jets and lanes alike.
template <typename T>
inline T Sign(const T& v) {
  return Select(v > T(0), T(1), Select(v < T(0), T(-1), T(0)));
}

/// tanh for the smooth Coulomb law: the branch-free kernel for doubles and
/// lanes (so the one-member loop and the lanes agree bit for bit); any
/// other scalar type's own tanh, except a dual number of automatic
/// differentiation (a Ceres Jet: value `a`, derivatives `v`), which gets the
/// same kernel on its value and tanh' = 1 - tanh^2 on its derivatives
/// (libm's tanh took a quarter of an output-error fit).
inline double SmoothSign(double x) { return Tanh(x); }
template <int N, int W>
inline Lanes<N, W> SmoothSign(const Lanes<N, W>& x) {
  return Tanh(x);
}
template <typename T>
inline T SmoothSign(const T& x) {
  using std::tanh;
  return tanh(x);
}
template <typename T>
  requires requires(T j) {
    { j.a } -> std::convertible_to<double>;
    j.v *= 1.0;
  }
inline T SmoothSign(const T& x) {
  const double t = Tanh(static_cast<double>(x.a));
  T out = x;
  out.a = t;
  out.v *= 1.0 - t * t;
  return out;
}

/// exp(-x) for x >= 0: the branch-free kernel for doubles and lanes (beyond
/// x = 40 it is below 5e-18 and taken as exp(-40)), the scalar type's own
/// exp for automatic differentiation.
inline double ExpNegative(double x) { return 1.0 / ExpPositive(Min(x, 40.0)); }
template <int N, int W>
inline Lanes<N, W> ExpNegative(const Lanes<N, W>& x) {
  return 1.0 / ExpPositive(Min(x, Lanes<N, W>(40.0)));
}
template <typename T>
inline T ExpNegative(const T& x) {
  using std::exp;
  return exp(-x);
}

/// One parameter of a friction model: a number, or a value per wheel.
template <typename Model>
struct FrictionParameter {
  const char* name;  ///< scenario key plant.NAME; per wheel NAME1, NAME2 elsewhere
  const char* unit;
  double Model::*scalar = nullptr;                 ///< a number ...
  std::array<double, 2> Model::*per_wheel = nullptr;  ///< ... or a value per wheel
  double lo = 0.0, hi = 0.0;                       ///< allowed range
  bool lo_open = false;                            ///< lo itself excluded
  /// Setting it to a value > 0 selects this model, 0 the exact Coulomb law
  /// (the tanh width of files written before models were named).
  bool selects = false;
};

/// The exact Coulomb law: F_s sign(omega) (docs/equations.md eq. 25).
template <typename T>
struct ExactCoulomb {
  static constexpr const char* kName = "coulomb";
  static constexpr std::array<FrictionParameter<ExactCoulomb<double>>, 0> Parameters() { return {}; }
  T Level(int, const T& fs, const T& omega) const { return fs * Sign(omega); }
  template <typename U>
  ExactCoulomb<U> As() const {
    return {};
  }
  template <typename A, typename B, typename F>
  static void Zip(A&, B&, F&&) {}
};

/// A smoothed Coulomb law, F_s tanh(omega / width): what identification fits.
template <typename T>
struct SmoothCoulomb {
  static constexpr const char* kName = "tanh";
  double width = 0.01;  ///< [rad/s]
  static constexpr std::array<FrictionParameter<SmoothCoulomb<double>>, 1> Parameters() {
    return {{{"coulomb_width", "rad/s", &SmoothCoulomb<double>::width, nullptr, 1e-6, 1e3, false, true}}};
  }
  T Level(int, const T& fs, const T& omega) const { return fs * SmoothSign(omega / Constant<T>(width)); }
  template <typename U>
  SmoothCoulomb<U> As() const {
    return {width};
  }
  template <typename A, typename B, typename F>
  static void Zip(A&, B&, F&&) {}
};

/// Stribeck friction: the level falls from a static value at rest to the
/// Coulomb level F_s as the speed grows,
///     level_i = (F_s,i + (F_static,i - F_s,i) exp(-(omega / omega_s)^2)) sign(omega)
/// (the Gaussian Stribeck curve of Armstrong-Helouvry, Dupont and Canudas de
/// Wit, Automatica 30 (1994)). F_static is per wheel, the Stribeck speed
/// omega_s shared.
template <typename T>
struct StribeckFriction {
  static constexpr const char* kName = "stribeck";
  std::array<T, 2> static_level{T(1.5), T(1.5)};  ///< F_static [N m]
  double speed = 0.1;                              ///< omega_s [rad/s]
  static constexpr std::array<FrictionParameter<StribeckFriction<double>>, 2> Parameters() {
    return {{{"F_static", "N m", nullptr, &StribeckFriction<double>::static_level, 0.0, 1e5, false, false},
             {"stribeck_speed", "rad/s", &StribeckFriction<double>::speed, nullptr, 1e-6, 1e3, false, false}}};
  }
  T Level(int i, const T& fs, const T& omega) const {
    const T u = omega / Constant<T>(speed);
    return (fs + (static_level[static_cast<std::size_t>(i)] - fs) * ExpNegative(u * u)) * Sign(omega);
  }
  template <typename U>
  StribeckFriction<U> As() const {
    return {{U(static_level[0]), U(static_level[1])}, speed};
  }
  template <typename A, typename B, typename F>
  static void Zip(A& a, B& b, F&& f) {
    f(a.static_level[0], b.static_level[0]);
    f(a.static_level[1], b.static_level[1]);
  }
};

/// A list of friction model templates: the variant a run uses and the
/// tuple of parameters a plant description keeps follow from it.
template <template <typename> class... Model>
struct FrictionList {
  template <typename T>
  using Variant = std::variant<Model<T>...>;
  using Set = std::tuple<Model<double>...>;
};

/// Every friction model, in one list: adding a model is adding its struct
/// above and its name here.
using FrictionModels = FrictionList<ExactCoulomb, SmoothCoulomb, StribeckFriction>;
/// One model on a value type, as a run uses it.
template <typename T>
using Friction = FrictionModels::Variant<T>;
/// Every model's parameters, as a plant description keeps them.
using FrictionSet = FrictionModels::Set;

/// Calls f(model) with the model a variant holds, by plain branches.
template <typename Variant, typename F>
decltype(auto) VisitFriction(const Variant& v, F&& f) {
  return VisitByBranches(v, std::forward<F>(f));
}

/// Calls f(static_cast<const Model<double>*>(nullptr)) for every model.
template <typename F>
void ForEachFrictionModel(F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (f(static_cast<const std::tuple_element_t<I, FrictionSet>*>(nullptr)), ...);
  }(std::make_index_sequence<std::tuple_size_v<FrictionSet>>{});
}

/// "coulomb, tanh, ...": the model names, for messages.
inline std::string FrictionNameList() {
  std::string out;
  ForEachFrictionModel([&out](const auto* tag) {
    out += (out.empty() ? "" : ", ") + std::string(std::remove_pointer_t<decltype(tag)>::kName);
  });
  return out;
}

/// The same model on another value type (lanes: every lane the same).
template <typename U>
Friction<U> FrictionAs(const Friction<double>& f) {
  return VisitFriction(f, [](const auto& m) -> Friction<U> { return m.template As<U>(); });
}

/// Whether two models can share lock-step lanes: the same model with the
/// same constants (widths, speeds); their per-wheel values may differ.
inline bool SameFrictionShape(const Friction<double>& a, const Friction<double>& b) {
  if (a.index() != b.index()) return false;
  return VisitFriction(a, [&](const auto& m) {
    using M = std::remove_cvref_t<decltype(m)>;
    const M& other = std::get<M>(b);
    // The declared constants decide; per-wheel values may differ by lane.
    for (const auto& d : M::Parameters())
      if (d.scalar && !(m.*d.scalar == other.*d.scalar)) return false;
    return true;
  });
}

/// Writes one member's model into lane l of a lane model of the same kind.
template <typename Lanes>
void SetFrictionLane(Friction<Lanes>& lanes, int l, const Friction<double>& one) {
  VisitFriction(one, [&](const auto& m) {
    using M = std::remove_cvref_t<decltype(m)>;
    auto& target = std::get<decltype(m.template As<Lanes>())>(lanes);
    M::Zip(target, m, [l](auto& lane_value, const double& value) { lane_value.Set(l, value); });
  });
}

}  // namespace asmc
