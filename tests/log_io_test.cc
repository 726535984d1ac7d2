// Adapting real logs: column maps, unit conversions, unsigned current,
// resampling of uneven stamps, speeds from encoder angles, and the
// identified-parameter file read back as a plant and an ensemble.

#include "app/log_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "app/errors.h"
#include "app/identify.h"
#include "tests/config_docs_check.h"
#include "app/params_document.h"
#include "app/scenario_io.h"
#include "core/ensemble.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

class LogIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("asmc_logio_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  std::string ErrorOf(const std::string& path, const LogReadOptions& o) {
    try {
      ReadWheelLog(path, o, nullptr);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected an error";
    return {};
  }
  fs::path dir_;
};

TEST_F(LogIoTest, HuskyStyleColumnsAreMappedAndConverted) {
  const std::string path = Write("pro.csv",
                                 "time,curL,curR,velL,velR\n"
                                 "0.0,2.0,3.0,0.13,-0.26\n"
                                 "0.5,0.0,4.0,0.0,-0.13\n"
                                 "1.0,1.59,0.59,0.26,0.0\n");
  LogReadOptions o;
  o.columns = ParseColumnMap("t=time,tau1=curR,tau2=curL,omega1=velR,omega2=velL", "--columns");
  o.speed_unit = "m/s";
  o.wheel_radius = 0.13;
  o.current = ParseCurrentToTorque("0.044:78.71:0.7:0.59", "--current-to-torque");
  o.unsigned_current = true;
  std::vector<std::string> notes;
  const ident::WheelLog log = ReadWheelLog(path, o, &notes);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_DOUBLE_EQ(log.dt, 0.5);
  const double K = 0.044 * 78.71 * 0.7;
  EXPECT_NEAR(log.omega[0][0], -2.0, 1e-12);  // right wheel, backwards
  EXPECT_NEAR(log.omega[1][0], 1.0, 1e-12);
  EXPECT_NEAR(log.tau[0][0], -K * (3.0 - 0.59), 1e-12);  // signed by the motion
  EXPECT_NEAR(log.tau[1][0], K * (2.0 - 0.59), 1e-12);
  // At rest the sign comes from the nearest moving sample.
  EXPECT_NEAR(log.tau[1][1], K * (0.0 - 0.59), 1e-12);
  EXPECT_NEAR(log.tau[0][2], -K * (0.59 - 0.59), 1e-12);
  EXPECT_TRUE(notes.empty());
}

TEST_F(LogIoTest, UnevenStampsAreResampledUniformly) {
  const std::string path = Write("uneven.csv",
                                 "t,omega1,omega2,tau1,tau2\n"
                                 "0.0,0,0,0,0\n0.1,1,2,1,2\n0.25,2.5,5,2.5,5\n0.3,3,6,3,6\n0.4,4,8,4,8\n");
  std::vector<std::string> notes;
  const ident::WheelLog log = ReadWheelLog(path, LogReadOptions{}, &notes);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("resampled"), std::string::npos);
  EXPECT_NEAR(log.dt, 0.1, 1e-12);
  ASSERT_EQ(log.size(), 5u);
  for (std::size_t k = 0; k < log.size(); ++k) {
    EXPECT_NEAR(log.t[k], 0.1 * k, 1e-12);
    EXPECT_NEAR(log.omega[0][k], 10.0 * log.t[k], 1e-9);  // linear data is interpolated exactly
    EXPECT_NEAR(log.tau[1][k], 20.0 * log.t[k], 1e-9);
  }
}

TEST_F(LogIoTest, SpeedsFromEncoderAnglesWhenNoSpeedColumns) {
  std::string text = "t,theta1,theta2,tau1,tau2\n";
  for (int k = 0; k < 100; ++k) {
    const double t = 0.01 * k;
    text += std::to_string(t) + "," + std::to_string(3.0 * t + 0.5 * t * t) + "," + std::to_string(-2.0 * t) +
            ",1,1\n";
  }
  std::vector<std::string> notes;
  const ident::WheelLog log = ReadWheelLog(Write("angles.csv", text), LogReadOptions{}, &notes);
  for (std::size_t k = 0; k < log.size(); ++k) {
    EXPECT_NEAR(log.omega[0][k], 3.0 + log.t[k], 1e-4);
    EXPECT_NEAR(log.omega[1][k], -2.0, 1e-4);
  }
  EXPECT_FALSE(notes.empty());
}

TEST_F(LogIoTest, BadLogsAreNamedWithTheirLineOrColumns) {
  LogReadOptions o;
  EXPECT_NE(ErrorOf(Write("cols.csv", "time,curL,curR\n0,1,1\n1,1,1\n"), o)
                .find("missing columns t, omega1 (or theta1), tau1, omega2 (or theta2), tau2 (found: time, "
                      "curL, curR"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write("back.csv", "t,omega1,omega2,tau1,tau2\n0,0,0,0,0\n1,0,0,0,0\n0.5,0,0,0,0\n"), o)
                .find("back.csv: line 4: time does not increase"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write("nan.csv", "t,omega1,omega2,tau1,tau2\n0,0,0,0,0\n1,nan,0,0,0\n"), o)
                .find("nan.csv: line 3, column 'omega1'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write("empty.csv", "t,omega1,omega2,tau1,tau2\n0,0,0,0,0\n\n1,0,0,0,0\n"), o)
                .find("empty.csv: line 3: empty row"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write("short.csv", "t,omega1,omega2,tau1,tau2\n0,0,0,0,0\n1,0,0\n"), o)
                .find("line 3: 3 fields, the header has 5"),
            std::string::npos);
  o.columns = ParseColumnMap("tau1=curX", "--columns");
  EXPECT_NE(
      ErrorOf(Write("map.csv", "t,omega1,omega2,tau1,tau2\n0,0,0,0,0\n1,0,0,0,0\n"), o)
          .find(
              "the column map tau1=curX names no column of the file (found: t, omega1, omega2, tau1, tau2)"),
      std::string::npos);
  EXPECT_THROW(ParseColumnMap("torque=curR", "--columns"), InputError);
  EXPECT_THROW(ParseColumnMap("tau1", "--columns"), InputError);
  EXPECT_THROW(ParseCurrentToTorque("0.044:78.71:1.5:0.59", "--current-to-torque"), InputError);
  EXPECT_THROW(ParseCurrentToTorque("0.044:78.71", "--current-to-torque"), InputError);
}

TEST_F(LogIoTest, ParamsFileBecomesAPlantAndAGaussianEnsemble) {
  const std::string path = Write("params.json", R"({
    "format": "asmc-params/1", "parametrisation": "base", "geometry": {"r": 0.12, "b": 0.2}, "coulomb_width": 0.02,
    "parameters": {"H_sum": {"value": 1.5}, "H_diff": {"value": 3.5}, "mca": {"value": 0.0}, "m_c": {"value": 999},
                   "F_v1": {"value": 0.4}, "F_v2": {"value": 0.6}, "F_s1": {"value": 1.1}, "F_s2": {"value": 0.9},
                   "tau_offset1": {"value": 0}, "tau_offset2": {"value": 0}},
    "covariance": {"names": ["H_sum", "F_v1"], "matrix": [[0.01, 0.0], [0.0, 0.0004]]}})");
  PlatformParams plant;
  GaussianUncertainty g;
  ApplyParamsFile(path, plant, &g);
  EXPECT_TRUE(plant.has_base_inertia);
  EXPECT_NEAR(plant.base_h11, 2.5, 1e-12);
  EXPECT_NEAR(plant.base_h12, -1.0, 1e-12);
  EXPECT_EQ(plant.m_c, PlatformParams{}.m_c);  // physical entries are not used by a base fit
  EXPECT_EQ(plant.r, 0.12);
  EXPECT_EQ(plant.F_v[1], 0.6);
  EXPECT_EQ(plant.friction, "tanh");
  EXPECT_EQ(std::get<SmoothCoulomb<double>>(plant.friction_models).width, 0.02);
  ASSERT_TRUE(g.Enabled());
  EnsembleSpec spec;
  spec.size = 4000;
  spec.gaussian = g;
  const auto members = DrawEnsemble(plant, spec);
  double mean = 0, var = 0;
  for (const auto& m : members) mean += (m.plant.base_h11 + m.plant.base_h12) / members.size();
  for (const auto& m : members)
    var += std::pow(m.plant.base_h11 + m.plant.base_h12 - mean, 2) / members.size();
  EXPECT_NEAR(mean, 1.5, 0.01);
  EXPECT_NEAR(std::sqrt(var), 0.1, 0.01);
  for (const auto& m : members) {
    EXPECT_NEAR(m.plant.base_h11 - m.plant.base_h12, 3.5, 1e-9);  // H_diff has no spread
    EXPECT_GE(m.plant.F_v[0], 0.0);
  }
  EXPECT_THROW(ApplyParamsFile(Write("bad.json", R"({"format": "other"})"), plant, nullptr), InputError);
}

// --inflate widens the ensemble of an identified plant: standard
// deviations K times, covariance K^2, the mean kept; a Gaussian of a few
// hundredths of a percent is flagged as a single plant; --inflate without
// --plant is refused.
TEST_F(LogIoTest, InflateWidensTheEnsembleAndANarrowOneIsFlagged) {
  const std::string path = Write("narrow.json", R"({
    "format": "asmc-params/1", "parametrisation": "base", "geometry": {"r": 0.1, "b": 0.15}, "coulomb_width": 0.01,
    "parameters": {"H_sum": {"value": 1.5}, "H_diff": {"value": 3.5}, "mca": {"value": 0.0},
                   "F_v1": {"value": 0.4}, "F_v2": {"value": 0.6}, "F_s1": {"value": 1.1}, "F_s2": {"value": 0.9},
                   "tau_offset1": {"value": 0}, "tau_offset2": {"value": 0}},
    "covariance": {"names": ["H_sum", "F_v1"], "matrix": [[1e-8, 0.0], [0.0, 0.0004]]}})");
  ScenarioRequest req;
  req.plant_file = path;
  const LoadedScenario plain = LoadScenario(req);
  const GaussianUncertainty& g = plain.scenario.ensemble.gaussian;
  ASSERT_TRUE(g.Enabled());
  bool flagged = false;
  for (const auto& n : plain.notes) flagged = flagged || n.find("nearly a single plant: standard deviation / value H_sum 0.0067 %") != std::string::npos;
  EXPECT_TRUE(flagged);
  req.inflate = 3.0;
  const LoadedScenario wide = LoadScenario(req);
  const GaussianUncertainty& w = wide.scenario.ensemble.gaussian;
  ASSERT_EQ(w.covariance.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(w.covariance[i], 9.0 * g.covariance[i], 1e-18);
  EXPECT_EQ(w.mean, g.mean);
  EXPECT_NE(w.source.find("standard deviations x 3"), std::string::npos) << w.source;
  ScenarioRequest alone;
  alone.inflate = 2.0;
  EXPECT_THROW(LoadScenario(alone), InputError);
  req.inflate = -1.0;
  EXPECT_THROW(LoadScenario(req), InputError);
}

// The writer and the reader sit side by side: what identify writes, with a
// covariance over two free parameters, reads back as the same plant and
// the same Gaussian.
TEST_F(LogIoTest, ParamsDocumentReadsBackAsThePlantItDescribes) {
  PlatformParams truth = PaperUpperPlatform();
  truth.F_v = {0.45, 0.55};
  truth.F_s = {1.2, 0.8};
  truth.tau_offset = {0.05, -0.02};
  ident::IdentOptions o;
  o.r = truth.r, o.b = truth.b, o.coulomb_width = 0.03;
  o.params = ident::DefaultParams(truth, ident::Parametrisation::kBase);
  ident::IdentResult r;
  r.method = ident::Method::kOutputError;
  r.theta = ident::ThetaOf(truth);
  r.free = {ident::kHsum, ident::kFv1};
  r.has_covariance = true;
  r.covariance.resize(2, 2);
  r.covariance << 0.04, 0.001, 0.001, 0.0009;
  r.correlation = r.covariance;
  r.std_error = {0.2, 0.03};
  r.condition_number = 12.0;
  ParamsEvidence ev;
  const nlohmann::json doc = ParamsDocument(r, o, ev);
  EXPECT_EQ(doc["parameters"]["F_v1"]["unit"], "N m s/rad");
  EXPECT_EQ(doc["parameters"]["H_sum"]["ci95"][1].get<double>(), r.theta[ident::kHsum] + 1.96 * 0.2);
  EXPECT_FALSE(doc["parameters"]["m_c"]["used"].get<bool>());
  const std::string path = Write("written.json", doc.dump());
  PlatformParams plant = PaperNominalPlatform();
  GaussianUncertainty g;
  ApplyParamsFile(path, plant, &g);
  const WheelInertia<double> want = ReducedInertia(truth), got = ReducedInertia(plant);
  EXPECT_NEAR(got.h11, want.h11, 1e-12);
  EXPECT_NEAR(got.h12, want.h12, 1e-12);
  EXPECT_NEAR(got.mca, want.mca, 1e-12);
  EXPECT_EQ(plant.F_s, truth.F_s);
  EXPECT_EQ(plant.tau_offset, truth.tau_offset);
  EXPECT_EQ(plant.friction, "tanh");
  ASSERT_EQ(g.names, (std::vector<std::string>{"H_sum", "F_v1"}));
  EXPECT_EQ(g.covariance[1], 0.001);
  EXPECT_EQ(g.mean[1], 0.45);

  nlohmann::json bad = doc;
  bad["parametrisation"] = "eigen";
  try {
    ApplyParamsFile(Write("bad-mode.json", bad.dump()), plant, nullptr);
    ADD_FAILURE() << "an unknown parametrisation was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("parametrisation: must be one of base, physical (got 'eigen')"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace asmc::app

namespace asmc::app {
namespace {

// The identification config's keys, as docs/identification.md tables them.
TEST(ConfigDocsTest, EveryIdentifyKeyIsDocumentedAndTheDocIsTheGeneratedTable) {
  ExpectTheDocumentedTable("identify", IdentifyConfigSchema(), IdentifyConfig{}, "docs/identification.md");
}

}  // namespace
}  // namespace asmc::app
