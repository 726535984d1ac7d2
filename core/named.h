#pragma once
/// Names of an enum's values in one table per enum: the name printed, the
/// parse and the "one of ..." list all come from it, so they cannot
/// disagree. A value's first row is its printed name; later rows for the
/// same value are aliases the parse accepts.

#include <array>
#include <cstddef>
#include <string>

namespace asmc {

template <typename E>
struct Named {
  const char* name;
  E value;
};

/// The printed name of `value`: its first row, or "?" when the table has none.
template <typename E, std::size_t N>
const char* NameOf(const std::array<Named<E>, N>& table, E value) {
  for (const auto& c : table)
    if (c.value == value) return c.name;
  return "?";
}

/// The value named `text` into *out; false when no row has that name.
template <typename E, std::size_t N>
bool ParseNamed(const std::array<Named<E>, N>& table, const std::string& text, E* out) {
  for (const auto& c : table)
    if (text == c.name) {
      *out = c.value;
      return true;
    }
  return false;
}

/// "a, b, c": every name of the table, aliases included, for messages.
template <typename E, std::size_t N>
std::string NameList(const std::array<Named<E>, N>& table) {
  std::string list;
  for (const auto& c : table) list += (list.empty() ? "" : ", ") + std::string(c.name);
  return list;
}

}  // namespace asmc
