#pragma once
/// Checks of command-line values: every flag is optional (a std::optional
/// that is empty when the flag was not given), and a given value is range
/// checked here with one error line naming the flag, what is allowed and
/// what was given.

#include <cstdint>
#include <optional>
#include <string>

namespace asmc::app {

/// A seed: a whole number in [0, 2^64 - 1], given in decimal, without
/// wrapping or clamping. Throws InputError naming the flag.
std::uint64_t ParseSeed(const std::string& flag, const std::string& text);
/// What every seed must be, for messages.
inline constexpr const char* kSeedRange = "must be a whole number in [0, 18446744073709551615]";
/// Decimal digits in [0, 2^64 - 1]: false on anything else (a sign, a
/// point, an exponent, a value beyond 2^64 - 1).
bool ParseUint64(const std::string& text, std::uint64_t* value);
/// A finite number in [lo, hi] (lo excluded when lo_open). Throws InputError naming the flag.
double CheckNumber(const std::string& flag, double value, double lo, double hi, bool lo_open = false);

}  // namespace asmc::app
