#pragma once
/// Visiting a std::variant by plain branches instead of std::visit's jump
/// table, so that the call inlines into a vectorised loop. The last
/// alternative is the fall-through: every path calls f exactly once, which
/// the compiler can see.

#include <cstddef>
#include <utility>
#include <variant>

namespace asmc {

/// Calls f on alternative I of v if v holds it, else on a later one.
template <std::size_t I, typename Variant, typename F>
decltype(auto) VisitFrom(const Variant& v, F&& f) {
  if constexpr (I + 1 == std::variant_size_v<Variant>) {
    return f(std::get<I>(v));
  } else {
    if (v.index() == I) return f(std::get<I>(v));
    return VisitFrom<I + 1>(v, std::forward<F>(f));
  }
}

template <typename Variant, typename F>
decltype(auto) VisitByBranches(const Variant& v, F&& f) {
  return VisitFrom<0>(v, std::forward<F>(f));
}

}  // namespace asmc
