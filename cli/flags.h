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
/// A whole number in [lo, hi]. Throws InputError naming the flag.
long long CheckCount(const std::string& flag, long long value, long long lo, long long hi);
/// A finite number in [lo, hi] (lo excluded when lo_open). Throws InputError naming the flag.
double CheckNumber(const std::string& flag, double value, double lo, double hi, bool lo_open = false);

}  // namespace asmc::app
