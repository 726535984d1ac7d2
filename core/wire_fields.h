#pragma once
/// The members each struct sends over the wire (core/wire.h), one list per
/// struct: `Fields<T>::kSent` names every member that travels, in order,
/// and `Fields<T>::kNotSent` the members an evaluation does not read. The
/// wire's Put and Get walk these lists and nothing else; a member of a
/// plain type (a number, an enum, a struct of numbers) travels as its
/// bytes, a string, a vector or an array of them element by element, a
/// struct with a list of its own by that list, the law and friction-model
/// tuples element by element from their registries.
///
/// A member added to a struct must join one of its two lists:
/// `WireFieldsTest.EveryMemberIsSentOrNamedAsNotSent` names the bytes of a
/// member neither list has, and fails for a member both lists name or a
/// value that does not come back.

#include <array>
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <vector>

#include "core/scenario.h"

namespace asmc::wire {

/// The lists of T; a struct without a specialisation travels as its bytes
/// (it must then be trivially copyable).
template <typename T>
struct Fields;

template <>
struct Fields<PlatformParams> {
  using T = PlatformParams;
  static constexpr auto kSent =
      std::make_tuple(&T::r, &T::b, &T::d, &T::m_c, &T::m_w, &T::I_zzc, &T::I_zzw, &T::I_yy, &T::a, &T::F_v, &T::F_s,
                      &T::tau_offset, &T::F_turn, &T::friction, &T::friction_models, &T::has_base_inertia,
                      &T::base_h11, &T::base_h12, &T::base_mca, &T::contact);
  static constexpr auto kNotSent = std::make_tuple();
};

template <>
struct Fields<ControllerConfig> {
  using T = ControllerConfig;
  static constexpr auto kSent =
      std::make_tuple(&T::type, &T::lambda, &T::switching, &T::width, &T::friction_compensation, &T::laws);
  static constexpr auto kNotSent = std::make_tuple();
};

template <>
struct Fields<TrajectoryConfig> {
  using T = TrajectoryConfig;
  static constexpr auto kSent = std::make_tuple(&T::type, &T::shape, &T::file, &T::t, &T::x, &T::y);
  static constexpr auto kNotSent = std::make_tuple();
};

template <>
struct Fields<ContactModel> {
  using T = ContactModel;
  static constexpr auto kSent =
      std::make_tuple(&T::engine, &T::mjcf, &T::wheel_joints, &T::chassis, &T::timestep, &T::integrator);
  static constexpr auto kNotSent = std::make_tuple();
};

template <>
struct Fields<TerrainOptions> {
  using T = TerrainOptions;
  static constexpr auto kSent = std::make_tuple(&T::slope, &T::slope_heading, &T::patches, &T::bump_height,
                                                &T::bump_spacing, &T::bump_from, &T::bump_to);
  static constexpr auto kNotSent = std::make_tuple();
};

/// The scenario as a run reads it. The true plant comes with each member;
/// the labels, the ensemble's box, the recording options and the real-time
/// link's faults are not read by an evaluation.
template <>
struct Fields<Scenario> {
  using T = Scenario;
  static constexpr auto kSent = std::make_tuple(&T::controller, &T::nominal, &T::trajectory, &T::simulation,
                                                &T::metrics, &T::initial, &T::contact, &T::terrain);
  static constexpr auto kNotSent =
      std::make_tuple(&T::name, &T::description, &T::plant, &T::ensemble, &T::record, &T::faults);
};

template <>
struct Fields<EnsembleMember> {
  using T = EnsembleMember;
  static constexpr auto kSent = std::make_tuple(&T::plant, &T::noise_seed, &T::control_period, &T::events, &T::label);
  static constexpr auto kNotSent = std::make_tuple();
};

// The kinds of member the wire walks into.
template <typename T>
inline constexpr bool kIsVector = false;
template <typename E, typename A>
inline constexpr bool kIsVector<std::vector<E, A>> = true;
template <typename T>
inline constexpr bool kIsTuple = false;
template <typename... E>
inline constexpr bool kIsTuple<std::tuple<E...>> = true;
template <typename T>
inline constexpr bool kIsArray = false;
template <typename E, std::size_t N>
inline constexpr bool kIsArray<std::array<E, N>> = true;

template <typename T, typename = void>
inline constexpr bool kHasFields = false;
template <typename T>
inline constexpr bool kHasFields<T, std::void_t<decltype(Fields<T>::kSent)>> = true;

/// f(member) for each member of `object` that travels, in order.
template <typename T, typename F>
void ForEachSentField(T& object, F&& f) {
  std::apply([&](auto... member) { (f(object.*member), ...); }, Fields<std::remove_const_t<T>>::kSent);
}

}  // namespace asmc::wire
