// Reading scenarios, overrides and gain files: the keys, the defaults and
// every bad input named in one line with its file, key and what is allowed.

#include "app/scenario_docs.h"
#include "app/scenario_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <type_traits>
#include <nlohmann/json.hpp>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/gains_io.h"
#include "app/tune_config.h"
#include "tuning/objective.h"
#include "core/metrics.h"
#include "app/run_output.h"
#include "tests/config_docs_check.h"
#include "core/friction.h"
#include "core/laws.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

class ScenarioIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("asmc_scenario_io_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  /// Loads and returns the error line; fails the test if loading succeeds.
  std::string ErrorOf(const ScenarioRequest& req) {
    try {
      LoadScenario(req);
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
      return msg;
    }
    ADD_FAILURE() << "expected an InputError for " << req.scenario;
    return {};
  }

  std::string ErrorOfYaml(const std::string& yaml) {
    ScenarioRequest req;
    req.scenario = Write("s.yaml", yaml);
    return ErrorOf(req);
  }

  fs::path dir_;
};

TEST_F(ScenarioIoTest, BuiltinsLoadWithTheirValues) {
  ScenarioRequest req;
  const LoadedScenario inf = LoadScenario(req);
  EXPECT_EQ(inf.source, "builtin:paper-infinity");
  EXPECT_EQ(inf.scenario.trajectory.type, TrajectoryType::kInfinity);
  EXPECT_EQ(inf.scenario.plant.I_zzc, 13.218);
  EXPECT_EQ(inf.scenario.nominal.I_zzc, 6.609);
  EXPECT_EQ(inf.scenario.controller.law<AsmcLaw>().k_max[1], 25.0);
  req.scenario = "paper-circle";
  EXPECT_EQ(LoadScenario(req).scenario.trajectory.type, TrajectoryType::kCircle);
  EXPECT_EQ(BuiltinScenarioNames().size(), 2u);
}

TEST_F(ScenarioIoTest, SetOverridesUseTheFileKeys) {
  ScenarioRequest req;
  req.sets = {"controller.switching=tanh",       "controller.width=0.1",
              "controller.lambda=[2, 3]",        "simulation.duration=12",
              "simulation.control_period=0.002", "simulation.substeps=3",
              "trajectory.type=circle",          "plant.m_c=120",
              "simulation.torque_limit=80"};
  const Scenario sc = LoadScenario(req).scenario;
  EXPECT_EQ(sc.controller.switching, Switching::kTanh);
  EXPECT_EQ(sc.controller.width, 0.1);
  EXPECT_EQ(sc.controller.lambda[0], 2.0);
  EXPECT_EQ(sc.controller.lambda[1], 3.0);
  EXPECT_EQ(sc.simulation.duration, 12.0);
  EXPECT_EQ(sc.simulation.control_period, 0.002);
  EXPECT_EQ(sc.simulation.substeps, 3);
  EXPECT_EQ(sc.trajectory.type, TrajectoryType::kCircle);
  EXPECT_EQ(sc.plant.m_c, 120.0);
  EXPECT_EQ(sc.simulation.torque_limit, 80.0);
  req.sets = {"controller.lambda=4"};  // a scalar sets both channels
  EXPECT_EQ(LoadScenario(req).scenario.controller.lambda[1], 4.0);
}

TEST_F(ScenarioIoTest, NominalGeometryFollowsThePlantUnlessGiven) {
  const std::string path = Write("g.yaml", "plant: {r: 0.12, d: 0.4}\nnominal: {d: 0.3}\n");
  ScenarioRequest req;
  req.scenario = path;
  const Scenario sc = LoadScenario(req).scenario;
  EXPECT_EQ(sc.nominal.r, 0.12);
  EXPECT_EQ(sc.nominal.d, 0.3);
  EXPECT_EQ(sc.plant.d, 0.4);
}

TEST_F(ScenarioIoTest, MissingFile) {
  ScenarioRequest req;
  req.scenario = (dir_ / "nope.yaml").string();
  const std::string e = ErrorOf(req);
  EXPECT_NE(e.find("nope.yaml"), std::string::npos);
  EXPECT_NE(e.find("built-in: paper-circle, paper-infinity"), std::string::npos) << e;
}

TEST_F(ScenarioIoTest, UnreadableFile) {
  ScenarioRequest req;
  req.scenario = dir_.string();  // a folder
  EXPECT_NE(ErrorOf(req).find("cannot read scenario file"), std::string::npos);
}

TEST_F(ScenarioIoTest, YamlSyntaxErrorNamesFileLineAndColumn) {
  const std::string e = ErrorOfYaml("plant:\n  m_c: [1, 2\nsimulation: {duration: 3}\n");
  EXPECT_NE(e.find("s.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST_F(ScenarioIoTest, UnknownKeySuggestsTheNearest) {
  std::string e = ErrorOfYaml("plant:\n  mc: 100\n");
  EXPECT_NE(e.find("unknown key 'plant.mc'; did you mean 'plant.m_c'?"), std::string::npos) << e;
  e = ErrorOfYaml("controler:\n  lambda: 1\n");
  EXPECT_NE(e.find("did you mean 'controller'"), std::string::npos) << e;
  ScenarioRequest req;
  req.sets = {"controller.swiching=sat"};
  e = ErrorOf(req);
  EXPECT_EQ(e.rfind("--set: unknown key 'controller.swiching'; did you mean 'controller.switching'?", 0), 0u)
      << e;
}

TEST_F(ScenarioIoTest, NonPositivePhysicalValues) {
  const std::pair<const char*, const char*> cases[] = {
      {"plant: {m_c: -5}", "plant.m_c: must be a finite number >= 0.001"},
      {"plant: {m_c: 0}", "plant.m_c: must be a finite number >= 0.001"},
      {"plant: {I_zzc: 0}", "plant.I_zzc: must be a finite number >= 1e-06"},
      {"nominal: {I_yy: -1}", "nominal.I_yy: must be a finite number >= 1e-08"},
      {"plant: {r: 0}", "plant.r: must be a finite number >= 0.001"}
      ,{"plant: {r: 1e-320}", "plant.r: must be a finite number >= 0.001"},
      {"trajectory: {period: 0}", "trajectory.period: must be a finite number > 0"},
      {"simulation: {control_period: -0.001}", "simulation.control_period: must be a finite number > 0"},
      {"simulation: {duration: 0}", "simulation.duration: must be a finite number > 0"},
      {"plant: {d: 0}",
       "plant.d: must be a finite non-zero number (at d = 0 the decoupling matrix J is singular)"},
      {"controller: {k_min: [30, 20]}", "controller.k_min[0]: must not exceed k_max[0]"},
      {"plant: {m_c: .nan}", "plant.m_c: must be a finite number (got '.nan')"},
      {"controller: {lambda: [1, .nan]}", "controller.lambda: must be a list of 2 finite numbers"},
      {"controller: {switching: sgn}", "controller.switching: must be one of sign, sat, tanh (got 'sgn')"},
      {"simulation: {substeps: 1.5}", "simulation.substeps: must be a whole number"},
      {"plant: {m_c: heavy}", "plant.m_c: must be a number (got 'heavy')"},
  };
  for (const auto& [yaml, expect] : cases) {
    const std::string e = ErrorOfYaml(yaml);
    EXPECT_NE(e.find("s.yaml: "), std::string::npos) << e;
    EXPECT_NE(e.find(expect), std::string::npos) << "for " << yaml << ": " << e;
  }
}

TEST_F(ScenarioIoTest, OverrideErrorsNameTheFlag) {
  ScenarioRequest req;
  req.sets = {"plant.m_c=-3"};
  EXPECT_EQ(ErrorOf(req).rfind("--set: plant.m_c: must be a finite number >= 0.001", 0), 0u);
  req.sets = {"plant.d=0"};
  EXPECT_EQ(ErrorOf(req).rfind("--set: plant.d:", 0), 0u);
  req.sets = {"controller.k_min=nan"};
  EXPECT_EQ(ErrorOf(req).rfind("--set: controller.k_min: must be a", 0), 0u) << ErrorOf(req);
  req.sets = {"simulation.duration"};
  EXPECT_NE(ErrorOf(req).find("expected key=value"), std::string::npos);
}

TEST_F(ScenarioIoTest, GainFileRoundTripAndErrors) {
  ControllerConfig cfg;
  cfg.lambda = {1.5, 2.5};
  cfg.switching = Switching::kTanh;
  cfg.width = 0.07;
  const std::string path = Write("gains.json", GainsToJson(cfg).dump());
  ScenarioRequest req;
  req.gains_file = path;
  const Scenario sc = LoadScenario(req).scenario;
  EXPECT_EQ(sc.controller.lambda[1], 2.5);
  EXPECT_EQ(sc.controller.switching, Switching::kTanh);
  EXPECT_EQ(sc.controller.width, 0.07);

  req.gains_file = Write("bad.json", R"({"lambda": [1, 1], "gamma": [3, 4]})");
  EXPECT_NE(ErrorOf(req).find("bad.json: epsilon: missing"), std::string::npos);
  req.gains_file = Write("bad2.json", R"({"lambda": [1], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sign", "width": 0.05})");
  EXPECT_NE(ErrorOf(req).find("bad2.json: lambda: must be an array of 2 numbers"), std::string::npos);
  req.gains_file = Write("bad3.json", R"({"lambda": [1, 1], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [30, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sign", "width": 0.05})");
  EXPECT_NE(ErrorOf(req).find("bad3.json: k_min[0]: must not exceed k_max[0]"), std::string::npos);
  req.gains_file = Write("bad4.json", "{not json");
  EXPECT_NE(ErrorOf(req).find("bad4.json: JSON syntax error"), std::string::npos);
}

TEST_F(ScenarioIoTest, WaypointTrajectoryFromCsv) {
  Write("path.csv", "t,x,y\n0,0.5,0\n5,1.5,1\n10,0.5,2\n");
  const std::string path =
      Write("w.yaml", "trajectory: {type: waypoints, file: path.csv}\nsimulation: {duration: 12}\n");
  ScenarioRequest req;
  req.scenario = path;
  const Scenario sc = LoadScenario(req).scenario;
  ASSERT_EQ(sc.trajectory.t.size(), 3u);
  const RunResult r = RunScenario(sc);
  EXPECT_FALSE(r.metrics.diverged);
  EXPECT_LT(r.metrics.tail_max, 0.01);

  Write("back.csv", "t,x,y\n0,0,0\n2,1,1\n1,2,2\n");
  req.scenario = Write("w2.yaml", "trajectory: {type: waypoints, file: back.csv}\n");
  EXPECT_NE(ErrorOf(req).find("back.csv: line 4: time must increase"), std::string::npos) << ErrorOf(req);
  Write("cols.csv", "time,x,y\n0,0,0\n2,1,1\n");
  req.scenario = Write("w3.yaml", "trajectory: {type: waypoints, file: cols.csv}\n");
  EXPECT_NE(ErrorOf(req).find("needs columns t, x, y (found: time, x, y)"), std::string::npos);
  Write("nan.csv", "t,x,y\n0,0,0\n2,nan,1\n");
  req.scenario = Write("w4.yaml", "trajectory: {type: waypoints, file: nan.csv}\n");
  EXPECT_NE(ErrorOf(req).find("nan.csv: line 3, column 'x'"), std::string::npos) << ErrorOf(req);
  req.scenario = Write("w5.yaml", "trajectory: {type: waypoints}\n");
  EXPECT_NE(ErrorOf(req).find("trajectory.file: required"), std::string::npos);
}

// What a gain file records: the scenario as a document of its keys, which
// reads back to the same scenario (noise, delay, limits, drawn control
// periods, the box, inline waypoints, an identified Gaussian, base inertia).
TEST_F(ScenarioIoTest, ScenarioDocumentsRoundTrip) {
  Write("path.csv", "t,x,y\n0,0.5,0\n5,1.5,1\n10,0.5,2\n");
  const std::vector<std::string> sources = {
      "paper-infinity", "paper-circle",
      Write("field.yaml", R"(name: field
simulation: {noise: {position: 0.002, heading: 0.003, wheel_speed: 0.02, seed: 12}, delay: true,
             torque_limit: 100, control_period: 0.002}
ensemble: {control_period: [0.001, 0.005], m_c: [75.2, 188], size: 7, corners: true}
controller: {type: asmc-projected, switching: tanh, width: 0.07, friction_compensation: true}
nominal: {F_v: [0.1, 0.2]}
)"),
      Write("way.yaml", "trajectory: {type: waypoints, file: path.csv}\nplant: {h11: 1.3, h12: 0.2, mca: 0.1}\n"),
      Write("gauss.yaml", R"(ensemble:
  gaussian: {names: [m_c, F_v1], mean: [120, 0.4], covariance: [4, 0.01, 0.01, 0.0025], source: fit.json}
)")};
  for (const std::string& source : sources) {
    ScenarioRequest req;
    req.scenario = source;
    const Scenario first = LoadScenario(req).scenario;
    const nlohmann::json doc = ScenarioDocument(first);
    req.scenario = Write("back.yaml", doc.dump(1));  // JSON is YAML
    const Scenario back = LoadScenario(req).scenario;
    EXPECT_EQ(ScenarioDocument(back), doc) << source;
    EXPECT_EQ(back.simulation.noise.position, first.simulation.noise.position);
    EXPECT_EQ(back.ensemble.control_period.hi, first.ensemble.control_period.hi);
    EXPECT_EQ(back.trajectory.t, first.trajectory.t);
    EXPECT_EQ(back.plant.has_base_inertia, first.plant.has_base_inertia);
    EXPECT_EQ(back.ensemble.gaussian.covariance, first.ensemble.gaussian.covariance);
    EXPECT_EQ(back.controller.type, first.controller.type);
  }
  // The document holds no key the scenario file could not hold.
  ScenarioRequest req;
  req.scenario = sources[2];
  const nlohmann::json doc = ScenarioDocument(LoadScenario(req).scenario);
  EXPECT_EQ(doc["simulation"]["torque_limit"], 100);
  EXPECT_EQ(doc["ensemble"]["control_period"], nlohmann::json::array({0.001, 0.005}));
  EXPECT_EQ(doc["simulation"]["delay"], 1);  // true reads as one sample
}

TEST_F(ScenarioIoTest, AtomicWriteLeavesNoTemporaryFiles) {
  const std::string target = (dir_ / "out" / "x.txt").string();
  WriteTextAtomically(target, "hello\n");
  EXPECT_EQ(ReadTextFile(target, "x"), "hello\n");
  EXPECT_THROW(WriteFileAtomically(target, [](const std::string&) { throw InputError("boom"); }), InputError);
  EXPECT_EQ(ReadTextFile(target, "x"), "hello\n");  // the old file survives a failed write
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_ / "out")) ++files;
  EXPECT_EQ(files, 1);
}

}  // namespace
}  // namespace asmc::app

namespace asmc::app {
namespace {

// docs/scenario.md holds the table `asmc scenarios --keys --markdown`
// writes, every key of the schema has a row there and every row names keys
// of the schema: a key added to app/scenario_io.cc without its row
// (`s.Document`, beside its Add), or a doc edited by hand, fails here.
TEST(ScenarioDocsTest, EveryKeyIsDocumentedAndTheDocIsTheGeneratedTable) {
  const std::vector<std::string> all = ScenarioSchema().Keys();
  const std::set<std::string> schema(all.begin(), all.end());
  std::set<std::string> documented;
  for (const KeyDoc& row : ScenarioKeyDocs())
    for (const std::string& k : row.keys) {
      if (k == "nominal.*") {
        for (const std::string& s : schema)
          if (s.rfind("nominal.", 0) == 0) documented.insert(s);
        continue;
      }
      EXPECT_TRUE(schema.count(k)) << "a row of app/scenario_io.cc documents " << k << ", which is no key";
      EXPECT_TRUE(documented.insert(k).second) << k << " is documented twice";
    }
  for (const std::string& k : schema) EXPECT_TRUE(documented.count(k)) << "no row documents " << k;
  std::ifstream in(std::string(ASMC_SOURCE_DIR) + "/docs/scenario.md");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find(ScenarioKeysMarkdown()), std::string::npos)
      << "docs/scenario.md differs from `asmc scenarios --keys --markdown`; write it again";
}

}  // namespace
}  // namespace asmc::app

namespace asmc::app {
namespace {

// docs/model.md names every law and every friction model of the registries
// (its law table and friction table): a law or model added without its
// row fails here.
TEST(ScenarioDocsTest, ModelDocsNameEveryLawAndFrictionModel) {
  std::ifstream in(std::string(ASMC_SOURCE_DIR) + "/docs/model.md");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  Laws::ForEach([&text](const auto* tag) {
    for (const char* n : std::remove_pointer_t<decltype(tag)>::kNames)
      EXPECT_NE(text.find("`" + std::string(n) + "`"), std::string::npos) << "docs/model.md leaves out law " << n;
  });
  ForEachFrictionModel([&text](const auto* tag) {
    const std::string n = std::remove_pointer_t<decltype(tag)>::kName;
    EXPECT_NE(text.find("`" + n + "`"), std::string::npos) << "docs/model.md leaves out friction model " << n;
  });
}

}  // namespace
}  // namespace asmc::app

namespace asmc::app {
namespace {

#ifdef ASMC_WITH_TUNING
// The tune and stress configs' keys, as docs/tuning.md tables them.
TEST(ConfigDocsTest, EveryTuneAndStressKeyIsDocumentedAndTheDocIsTheGeneratedTable) {
  ExpectTheDocumentedTable("tune", TuneConfigSchema(), DefaultTuneConfig(), "docs/tuning.md");
  ExpectTheDocumentedTable("stress", StressConfigSchema(), tuning::StressOptions{}, "docs/tuning.md");
}
#endif

#ifdef ASMC_WITH_TUNING
// A metric has one name: docs/metrics.md holds the table `asmc scenarios
// --metrics` writes from the rows; every metric tuning scores is a row of
// that name, in the rows' order, the key of the run document (with the
// value tuning scores: a per-wheel one's larger channel) and the name of
// its weight, limit and criterion in a tune config.
TEST(MetricsDocsTest, AMetricHasOneNameInTheRunDocumentTuningAndTheDocs) {
  std::ifstream in(std::string(ASMC_SOURCE_DIR) + "/docs/metrics.md");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find(MetricsMarkdown()), std::string::npos)
      << "docs/metrics.md differs from `asmc scenarios --metrics`; write it again";
  RunMetrics m;
  m.has_gain_bounds = true;
  double v = 0.25;
  ForEachMetric(m, [&v](const MetricRow&, auto& x) {
    using T = std::remove_reference_t<decltype(x)>;
    if constexpr (std::is_array_v<T>) x[0] = v, x[1] = 2 * v;
    else if constexpr (std::is_same_v<T, double>) x = v;
    v += 0.25;
  });
  const nlohmann::json doc = MetricsToJson(m);
  const std::vector<std::string> keys = TuneConfigSchema().Keys();
  const std::set<std::string> config(keys.begin(), keys.end());
  int j = 0;
  for (const MetricRow& row : kMetricRows) {
    ASSERT_TRUE(doc.contains(row.name) || row.kind == MetricRow::Kind::kText) << row.name;
    if (!row.scored) continue;
    ASSERT_LT(j, tuning::kMetricCount);
    EXPECT_STREQ(tuning::kMetrics[static_cast<std::size_t>(j)].name, row.name);
    const nlohmann::json& value = doc[row.name];
    EXPECT_EQ(value.is_array() ? std::max(value[0].get<double>(), value[1].get<double>()) : value.get<double>(),
              tuning::MetricValue(m, j))
        << row.name;
    for (const std::string& key : {"objective.weights." + std::string(row.name), "constraints." + std::string(row.name) + "_max",
                                   "criteria." + std::string(row.name)})
      EXPECT_TRUE(config.count(key)) << "no tune config key " << key;
    ++j;
  }
  EXPECT_EQ(j, tuning::kMetricCount);
}
#endif

// A pattern documents the keys it names and no others.
TEST(ConfigDocsTest, APatternMatchesItsKeysOnly) {
  const KeyDoc row{{"criteria.METRIC", "variables.shared_PARAM"}, "", ""};
  EXPECT_GT(RowDocuments(row, "criteria.tail_rms"), 0u);
  EXPECT_GT(RowDocuments(row, "variables.shared_k_min"), 0u);
  EXPECT_EQ(RowDocuments(row, "criteria"), 0u);
  EXPECT_EQ(RowDocuments(row, "criteria.tail_rms.extra"), 0u);
  EXPECT_EQ(RowDocuments(row, "variables.k_min"), 0u);
  // The row that names a key, or fixes more of it, documents it.
  const std::vector<KeyDoc> rows = {row, {{"variables.PARAM"}, "", ""}, {{"variables.width"}, "", ""}};
  EXPECT_EQ(DocumentingRow(rows, "variables.shared_k"), &rows[0]);
  EXPECT_EQ(DocumentingRow(rows, "variables.k"), &rows[1]);
  EXPECT_EQ(DocumentingRow(rows, "variables.width"), &rows[2]);
  bool ambiguous = false;
  const std::vector<KeyDoc> tie = {{{"a.X"}, "", ""}, {{"a.Y"}, "", ""}};
  EXPECT_EQ(DocumentingRow(tie, "a.b", &ambiguous), nullptr);
  EXPECT_TRUE(ambiguous);
}

}  // namespace
}  // namespace asmc::app
