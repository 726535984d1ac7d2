#include "core/format.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <cstdio>

namespace asmc {

std::string FormatNumber(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

std::string FormatNumber(const char* format, double v) {
  char b[256];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

bool ParseNumber(std::string_view text, double* out) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty() || text.front() == '+') return false;  // one sign at most
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return false;
  *out = v;
  return true;
}

bool ParseFiniteNumber(std::string_view text, double* out) {
  double v = 0.0;
  if (!ParseNumber(text, &v) || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool ParseUint64(std::string_view text, std::uint64_t* out) {
  if (text.empty() || text.size() > 20 || text.find_first_not_of("0123456789") != std::string_view::npos) return false;
  std::uint64_t v = 0;
  for (char c : text) {
    const auto digit = static_cast<std::uint64_t>(c - '0');
    if (v > (std::numeric_limits<std::uint64_t>::max() - digit) / 10) return false;
    v = v * 10 + digit;
  }
  *out = v;
  return true;
}

}  // namespace asmc
