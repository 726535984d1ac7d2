// Adaptation that survives measurement noise (docs/model.md, "Adaptation
// under noise"): the gain laws fed the sliding variable that noise alone
// makes, and the one a lasting disturbance makes, and the nesting of the
// adaptive super-twisting law over the fixed-gain one.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/laws.h"
#include "core/scenario.h"

namespace asmc {
namespace {

constexpr double kTs = 1e-3;

/// The gain after `steps` steps of the law fed s = bias + sigma N(0, 1)
/// on both channels, with sign switching; `mean`, when given, receives
/// the gain's average over the second half of the steps.
template <typename Law>
double GainAfter(const Law& law, double bias, double sigma, int steps, double* mean = nullptr) {
  typename Law::template State<double> st;
  law.Reset(st);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> z(0.0, 1.0);
  double k[2], sum = 0.0;
  for (int n = 0; n < steps; ++n) {
    double s[2], sw[2];
    for (int i = 0; i < 2; ++i) {
      s[i] = bias + sigma * z(rng);
      sw[i] = s[i] > 0 ? 1.0 : (s[i] < 0 ? -1.0 : 0.0);
    }
    law.Advance(st, s, sw, kTs);
    law.Gain(st, k);
    if (2 * n >= steps) sum += k[0];
  }
  if (mean) *mean = sum / (steps - steps / 2);
  return k[0];
}

AsmcLaw Variant(const char* name) {
  ControllerConfig c;
  c.type = name;
  AsmcLaw& law = c.law<AsmcLaw>();
  law.gamma = {20.0, 20.0};
  law.epsilon = {0.02, 0.02};
  law.k_min = {2.0, 2.0};
  law.k_max = {40.0, 40.0};
  law.k_init = {10.0, 10.0};
  law.s_filter = {0.05, 0.05};
  law.ueq_rate = {20.0, 20.0};
  law.ueq_margin = {1.0, 1.0};
  law.ueq_ratio = {0.9, 0.9};
  return std::get<AsmcLaw>(c.Active());
}

// Noise of sigma = epsilon = 0.02 m/s on s (mean |s| = 0.016 m/s, below
// epsilon) winds Plestan's law up: the samples above epsilon weigh |s|
// each, and mu drifts at gamma E[|s| sign(|s| - eps)] = gamma sigma
// sqrt(2/pi) (2 e^(-1/2) - 1) = 0.068 m/s^2 per s, 4.1 in 60 s. The
// filtered law sees the mean and lowers its gain to K_min. A lasting s of
// 0.05 m/s raises both.
TEST(AdaptationTest, FilteredPlestanLawDoesNotWindUpOnNoiseButRisesOnADisturbance) {
  const AsmcLaw plain = Variant("asmc-projected"), filtered = Variant("asmc-filtered");
  EXPECT_EQ(filtered.variant, AsmcLaw::kFiltered);
  const int steps = 60000;  // 60 s
  const double drift = 20.0 * 0.02 * std::sqrt(2.0 / M_PI) * (2.0 * std::exp(-0.5) - 1.0);
  EXPECT_NEAR(GainAfter(plain, 0.0, 0.02, steps), 10.0 + 60.0 * drift, 0.4);
  EXPECT_EQ(GainAfter(filtered, 0.0, 0.02, steps), 2.0);
  EXPECT_EQ(GainAfter(plain, 0.05, 0.02, steps), 40.0);
  EXPECT_EQ(GainAfter(filtered, 0.05, 0.02, steps), 40.0);
  // With no noise and s below epsilon, both come down.
  EXPECT_EQ(GainAfter(filtered, 0.01, 0.0, steps), 2.0);
}

// The equivalent-control law: noise alone flips sw(s) at random, its
// average is near 0 and the gain falls to about K_min + margin; a
// disturbance that keeps s positive 70 % of the time makes |u_eq| = 0.4 k,
// and the gain settles where k = 0.4 k / 0.9 + 1, at 1.8 m/s^2, from any
// start (on average: the filter of 0.2 s still passes some of the noise).
TEST(AdaptationTest, EquivalentControlGainFollowsTheDisturbanceAndNotTheNoise) {
  AsmcLaw law = Variant("asmc-equivalent");
  EXPECT_EQ(law.variant, AsmcLaw::kEquivalent);
  law.s_filter = {0.2, 0.2};
  law.k_min = {0.5, 0.5};
  const int steps = 120000;
  double mean = 0.0;
  GainAfter(law, 0.0, 0.05, steps, &mean);
  EXPECT_LT(mean, 1.3);  // the margin of 1 and the filter's leftover noise
  const double share = 0.7;
  const double bias = 0.05 * 0.5244;  // P(bias + 0.05 N > 0) = 0.7
  for (double start : {0.6, 30.0}) {
    AsmcLaw from = law;
    from.k_init = {start, start};
    GainAfter(from, bias, 0.05, steps, &mean);
    const double settled = 1.0 / (1.0 - (2.0 * share - 1.0) / 0.9);
    EXPECT_NEAR(mean, settled, 0.15) << "from " << start;
  }
}

// The adaptive super-twisting law raises alpha while |s| is above its
// threshold, lowers it below, and keeps it in [alpha_min, alpha_max].
TEST(AdaptationTest, AdaptiveSuperTwistingGainMovesWithTheThresholdWithinItsBounds) {
  AdaptiveSuperTwistingLaw law;
  law.alpha_min = {1.0, 1.0};
  law.alpha_max = {12.0, 12.0};
  law.alpha_init = {5.0, 5.0};
  law.alpha_rate = {4.0, 4.0};
  law.ast_threshold = {0.02, 0.02};
  EXPECT_NEAR(GainAfter(law, 0.05, 0.0, 500), 5.0 + 0.5 * 4.0, 1e-9);   // 0.5 s up at 4 per s
  EXPECT_NEAR(GainAfter(law, 0.005, 0.0, 500), 5.0 - 0.5 * 4.0, 1e-9);  // 0.5 s down
  EXPECT_EQ(GainAfter(law, 0.05, 0.0, 10000), 12.0);
  EXPECT_EQ(GainAfter(law, 0.0, 0.0, 10000), 1.0);
}

// A law that contains another: adaptive super-twisting with alpha_rate = 0,
// alpha = alpha_init and beta_ratio = beta / alpha runs the fixed law's
// loop, to rounding; asmc-equivalent with ueq_rate = 0 and asmc-filtered
// with gamma = 0 are fixed-gain SMC at k_init.
TEST(AdaptationTest, NestedLawsReduceToTheirSpecialCases) {
  Scenario sta = PaperScenario(TrajectoryType::kInfinity);
  sta.simulation.duration = 10.0;
  sta.controller.switching = Switching::kSat;
  sta.controller.width = 0.2;
  sta.controller.type = "super-twisting";
  Scenario ast = sta;
  ast.controller.type = "adaptive-super-twisting";
  auto& a = ast.controller.law<AdaptiveSuperTwistingLaw>();
  const auto& f = sta.controller.law<SuperTwistingLaw>();
  for (int i = 0; i < 2; ++i) {
    a.alpha_rate[i] = 0.0;
    a.alpha_init[i] = f.alpha[i];
    a.beta_ratio[i] = f.beta[i] / f.alpha[i];
  }
  const RunMetrics m_sta = RunScenario(sta).metrics, m_ast = RunScenario(ast).metrics;
  EXPECT_NEAR(m_ast.tail_rms, m_sta.tail_rms, 1e-9 * (1.0 + m_sta.tail_rms));
  EXPECT_NEAR(m_ast.effort, m_sta.effort, 1e-6 * m_sta.effort);

  Scenario smc = sta;
  smc.controller.type = "smc";
  smc.controller.law<SmcLaw>().k = {14.0, 22.0};
  const RunMetrics m_smc = RunScenario(smc).metrics;
  for (const char* name : {"asmc-equivalent", "asmc-filtered"}) {
    Scenario nested = sta;
    nested.controller.type = name;
    auto& l = nested.controller.law<AsmcLaw>();
    l.k_init = {14.0, 22.0};
    l.ueq_rate = {0.0, 0.0};
    l.gamma = {0.0, 0.0};
    const RunMetrics m = RunScenario(nested).metrics;
    EXPECT_EQ(m.tail_rms, m_smc.tail_rms) << name;
    EXPECT_EQ(m.effort, m_smc.effort) << name;
  }
}

}  // namespace
}  // namespace asmc
