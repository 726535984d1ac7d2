// The one number formatter and parser (core/format.h): what every message,
// flag and file of asmc reads and writes numbers with.

#include "core/format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <utility>

namespace asmc {
namespace {

TEST(FormatTest, FormatsWithSignificantDigitsAsPrintfDoes) {
  EXPECT_EQ(FormatNumber(0.5), "0.5");
  EXPECT_EQ(FormatNumber(13.218), "13.218");
  EXPECT_EQ(FormatNumber(1234567.0), "1.23457e+06");
  EXPECT_EQ(FormatNumber(2.5614, 4), "2.561");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatNumber("%.2f s", 0.4271), "0.43 s");
}

TEST(FormatTest, ParsesWholeTextsOnly) {
  double v = 0.0;
  for (const auto& [text, want] : {std::pair{"1", 1.0}, {"-2.5e3", -2500.0}, {"+0.25", 0.25}, {"1e-300", 1e-300}}) {
    EXPECT_TRUE(ParseFiniteNumber(text, &v)) << text;
    EXPECT_EQ(v, want) << text;
  }
  for (const char* bad : {"", "+", "++1", "1.5x", " 1", "1 ", "0x10", "one", "1,5", "--1"}) {
    v = 7.0;
    EXPECT_FALSE(ParseNumber(bad, &v)) << "'" << bad << "'";
    EXPECT_EQ(v, 7.0) << "a refused text leaves the value alone: '" << bad << "'";
  }
  // Infinity and NaN are numbers, not finite ones; beyond a double too.
  EXPECT_TRUE(ParseNumber("inf", &v));
  EXPECT_TRUE(std::isinf(v));
  EXPECT_TRUE(ParseNumber("nan", &v));
  for (const char* text : {"inf", "nan", "-inf", "1e400"}) EXPECT_FALSE(ParseFiniteNumber(text, &v)) << text;
  // What the formatter writes, the parser reads back to the same double.
  for (double x : {0.1, 1.0 / 3.0, -6.02214076e23, 5e-324}) {
    ASSERT_TRUE(ParseFiniteNumber(FormatNumber(x, 17), &v));
    EXPECT_EQ(v, x);
  }
}

}  // namespace
}  // namespace asmc
