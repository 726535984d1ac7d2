#pragma once
/// The one number formatter of messages, reports and figures.

#include <string>

namespace asmc {

/// `v` with `digits` significant digits, as printf's %g writes it ("0.5",
/// "1.25e+06", "inf", "nan"); the default is an ostream's.
std::string FormatNumber(double v, int digits = 6);
/// `v` in one printf conversion of a double ("%.2f", "%.17g", "x = %g m").
std::string FormatNumber(const char* format, double v);

}  // namespace asmc
