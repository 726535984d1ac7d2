#pragma once
/// Every control law, in one list (core/law.h says what a law provides).
/// Adding a law is adding its header and its type here: the scenario keys,
/// the gain file, validation, tuning and both simulation paths follow.

#include <cstddef>
#include <string>
#include <tuple>
#include <utility>
#include <variant>

#include "core/visit.h"

#include "core/law_adaptive_super_twisting.h"
#include "core/law_asmc.h"
#include "core/law_smc.h"
#include "core/law_super_twisting.h"

namespace asmc {

template <typename... L>
struct LawRegistry {
  using Variant = std::variant<L...>;  ///< one law, as a run uses it
  using Tuple = std::tuple<L...>;      ///< every law's parameters, as a config keeps them
  template <typename V>
  using StateVariant = std::variant<typename L::template State<V>...>;
  /// Calls f(static_cast<const Law*>(nullptr)) for every law type.
  template <typename F>
  static void ForEach(F&& f) {
    (f(static_cast<const L*>(nullptr)), ...);
  }
};

using Laws = LawRegistry<AsmcLaw, SmcLaw, SuperTwistingLaw, AdaptiveSuperTwistingLaw>;
using LawVariant = Laws::Variant;
using LawSet = Laws::Tuple;

/// Calls f(law) with the law a variant holds, by plain branches (inlined
/// into a vectorised loop, unlike a jump table).
template <typename Variant, typename F>
decltype(auto) VisitLaw(const Variant& v, F&& f) {
  return VisitByBranches(v, std::forward<F>(f));
}

/// "asmc, asmc-projected, ..., smc, ...": every law name, for messages.
inline std::string LawNameList() {
  std::string out;
  Laws::ForEach([&out](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    for (const char* n : L::kNames) out += (out.empty() ? "" : ", ") + std::string(n);
  });
  return out;
}

/// Whether some law has this name.
inline bool IsLawName(const std::string& name) {
  bool found = false;
  Laws::ForEach([&](const auto* tag) {
    using L = std::remove_cv_t<std::remove_pointer_t<decltype(tag)>>;
    for (const char* n : L::kNames) found = found || name == n;
  });
  return found;
}

}  // namespace asmc
