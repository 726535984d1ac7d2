#include "core/platform.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace asmc {
namespace {

TEST(PlatformTest, ReducedInertiaMatchesModelFormula) {
  PlatformParams p = PaperNominalPlatform();
  p.a = 0.05;
  const double m = p.m_c + 2 * p.m_w;
  const double I = p.I_zzc + p.m_c * p.a * p.a + 2 * p.m_w * p.b * p.b + 2 * p.I_zzw;
  const double c = p.r / (2 * p.b);
  const WheelInertia<double> h = ReducedInertia(p);
  EXPECT_DOUBLE_EQ(h.h11, m * p.r * p.r / 4 + I * c * c + p.I_yy);
  EXPECT_DOUBLE_EQ(h.h12, m * p.r * p.r / 4 - I * c * c);
  EXPECT_DOUBLE_EQ(h.mca, p.m_c * p.a);
}

TEST(PlatformTest, ReducedInertiaIsPositiveDefinite) {
  for (const PlatformParams& p : {PaperNominalPlatform(), PaperUpperPlatform()}) {
    const WheelInertia<double> h = ReducedInertia(p);
    EXPECT_GT(h.h11, std::abs(h.h12));
  }
}

TEST(PlatformTest, PaperUpperValues) {
  const PlatformParams p = PaperUpperPlatform();
  EXPECT_EQ(p.m_c, 188.0);
  EXPECT_EQ(p.I_zzc, 13.218);
  EXPECT_EQ(p.I_yy, 0.278);
  EXPECT_EQ(p.F_v[0], 0.5);
  EXPECT_EQ(p.F_s[1], 1.0);
  EXPECT_TRUE(p.Validate().empty());
}

TEST(PlatformTest, ValidateNamesTheBadParameter) {
  struct Case {
    void (*mutate)(PlatformParams&);
    const char* key;
  };
  const Case cases[] = {
      {[](PlatformParams& p) { p.r = 0; }, "r:"},
      {[](PlatformParams& p) { p.b = -1; }, "b:"},
      {[](PlatformParams& p) { p.d = 0; }, "d:"},
      {[](PlatformParams& p) { p.m_c = -94; }, "m_c:"},
      {[](PlatformParams& p) { p.I_zzc = 0; }, "I_zzc:"},
      {[](PlatformParams& p) { p.I_yy = std::nan(""); }, "I_yy:"},
      {[](PlatformParams& p) { p.F_v[1] = -0.1; }, "F_v[1]:"},
      {[](PlatformParams& p) { p.F_s[0] = std::numeric_limits<double>::infinity(); }, "F_s[0]:"},
  };
  for (const Case& c : cases) {
    PlatformParams p;
    c.mutate(p);
    const std::string msg = p.Validate();
    EXPECT_EQ(msg.rfind(c.key, 0), 0u) << msg;
  }
  PlatformParams p;
  p.d = 0;
  EXPECT_NE(p.Validate().Text().find("singular"), std::string::npos);
  p.d = -0.3;  // a point behind the axle is still a valid output
  EXPECT_TRUE(p.Validate().empty());
}

}  // namespace
}  // namespace asmc
