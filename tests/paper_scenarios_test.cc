// Both built-in paper scenarios with the paper's gains (docs/equations.md sections 5
// and 7): |e| below 1 cm within 9 s and for the rest of the run, and the
// adapted gains inside their bounds. Sign switching is not bit-reproducible
// across machines, so only invariants are compared.

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "app/scenario_io.h"
#include "core/scenario.h"

namespace asmc {
namespace {

class PaperScenarioTest : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(PaperScenarioTest, TracksWithin9SecondsWithGainsInBounds) {
  const auto& [name, switching] = GetParam();
  app::ScenarioRequest req;
  req.scenario = name;
  req.sets = {"controller.switching=" + switching};
  const Scenario sc = app::LoadScenario(req).scenario;
  ASSERT_EQ(sc.plant.m_c, 188.0);
  ASSERT_EQ(sc.nominal.m_c, 94.0);
  ASSERT_EQ(sc.controller.lambda[0], 1.0);
  std::vector<LogRow> log;
  const RunResult r = RunScenario(sc, nullptr, 0, &log);
  ASSERT_FALSE(r.metrics.diverged);
  EXPECT_TRUE(r.metrics.converged);
  EXPECT_LT(r.metrics.convergence, 9.0);
  for (const LogRow& row : log) {
    if (row[0] >= 9.0) {
      ASSERT_LT(std::hypot(row[12], row[13]), 0.01) << "t = " << row[0];
    }
    for (int i = 0; i < 2; ++i) {
      ASSERT_GE(row[16 + i], sc.controller.law<AsmcLaw>().k_min[i]);
      ASSERT_LE(row[16 + i], sc.controller.law<AsmcLaw>().k_max[i]);
    }
  }
  // The sliding variables are near zero within about a second (paper, Fig. 7).
  EXPECT_LT(r.metrics.reaching, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Paper, PaperScenarioTest,
                         ::testing::Combine(::testing::Values("paper-infinity", "paper-circle"),
                                            ::testing::Values("sign", "sat")));

// The built-in scenario files and the core's presets are the same scenario.
TEST(PaperScenarioTest, BuiltinFilesEqualTheCorePresets) {
  for (const auto& [name, type] : {std::pair{"paper-infinity", TrajectoryType::kInfinity},
                                   std::pair{"paper-circle", TrajectoryType::kCircle}}) {
    app::ScenarioRequest req;
    req.scenario = name;
    EXPECT_EQ(app::ScenarioDocument(app::LoadScenario(req).scenario), app::ScenarioDocument(PaperScenario(type)))
        << name;
  }
}

TEST(PaperScenarioChatteringTest, SignChattersFarMoreThanSat) {
  app::ScenarioRequest req;
  req.scenario = "paper-infinity";
  const RunResult sign = RunScenario(app::LoadScenario(req).scenario);
  req.sets = {"controller.switching=sat"};
  const RunResult sat = RunScenario(app::LoadScenario(req).scenario);
  // The discrete-time sign law switches the torque by ~hundreds of N m per sample.
  EXPECT_GT(sign.metrics.chattering, 100.0 * sat.metrics.chattering);
  EXPECT_GT(sign.metrics.torque_rms, 50.0);
}

}  // namespace
}  // namespace asmc
