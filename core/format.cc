#include "core/format.h"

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

}  // namespace asmc
