#include "cli/flags.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "cli/errors.h"
#include "core/format.h"

namespace asmc::app {
namespace {

}  // namespace

bool ParseUint64(const std::string& text, std::uint64_t* value) {
  if (text.empty() || text.size() > 20 || text.find_first_not_of("0123456789") != std::string::npos) return false;
  std::uint64_t v = 0;
  for (char c : text) {
    const std::uint64_t digit = static_cast<std::uint64_t>(c - '0');
    if (v > (std::numeric_limits<std::uint64_t>::max() - digit) / 10) return false;
    v = v * 10 + digit;
  }
  *value = v;
  return true;
}

std::uint64_t ParseSeed(const std::string& flag, const std::string& text) {
  std::uint64_t v = 0;
  if (!ParseUint64(text, &v)) throw MakeInputError(flag, std::string(kSeedRange) + " (got '" + text + "')");
  return v;
}

double CheckNumber(const std::string& flag, double value, double lo, double hi, bool lo_open) {
  if (!std::isfinite(value) || (lo_open ? value <= lo : value < lo) || value > hi)
    throw MakeInputError(flag, "must be a finite number " + std::string(lo_open ? "> " : ">= ") + FormatNumber(lo) +
                                   ", at most " + FormatNumber(hi) + " (got " + FormatNumber(value) + ")");
  return value;
}

}  // namespace asmc::app
