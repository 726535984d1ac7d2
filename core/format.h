#pragma once
/// The one number formatter and parser of messages, reports, figures,
/// flags and files.

#include <cstdint>
#include <string>
#include <string_view>

namespace asmc {

/// `v` with `digits` significant digits, as printf's %g writes it ("0.5",
/// "1.25e+06", "inf", "nan"); the default is an ostream's.
std::string FormatNumber(double v, int digits = 6);
/// `v` in one printf conversion of a double ("%.2f", "%.17g", "x = %g m").
std::string FormatNumber(const char* format, double v);

/// `text` as a number, the whole of it (an optional leading '+', then what
/// strtod reads in the C locale: "1", "-2.5e3", "inf", "nan"); false on
/// anything else, an empty text or trailing characters included.
bool ParseNumber(std::string_view text, double* out);
/// The same, and the number is finite.
bool ParseFiniteNumber(std::string_view text, double* out);
/// Decimal digits in [0, 2^64 - 1] (a seed): false on anything else (a
/// sign, a point, an exponent, a value beyond 2^64 - 1).
bool ParseUint64(std::string_view text, std::uint64_t* out);

}  // namespace asmc
