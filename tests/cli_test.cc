// The asmc binary end to end: outputs of a good run, and for each bad input
// one error line, a non-zero exit and no output file.

#include <algorithm>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <csignal>
#include <unistd.h>

#include <cmath>
#include <chrono>
#include <thread>
#include <cstdio>
#include <map>
#include <set>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/dynamics.h"
#include "core/format.h"
#include "core/laws.h"
#include "core/scenario.h"
#include "tests/cli_fixture.h"
#include "cli/plot.h"  // PlotRows: the envelope a long run is drawn from

#ifdef ASMC_WITH_TUNING
#include "app/tune_config.h"  // Fingerprint, to forge a checkpoint's checksum
#include "tuning/candidates.h"  // AutoCandidates: the laws a comparison holds
#endif

namespace {

TEST_F(CliTest, SimulateWritesLogMetricsAndFigures) {
  const std::string csv = (dir_ / "run.csv").string();
  const std::string metrics = (dir_ / "m.json").string();
  const std::string plots = (dir_ / "plots").string();
  const Result r =
      Run("simulate --scenario paper-circle --set simulation.duration=3 --set controller.switching=sat "
          "--out " +
          csv + " --metrics " + metrics + " --plot " + plots);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,phi,theta1,theta2,omega1,omega2,tau1,tau2,yd1,yd2,e1,e2,s1,s2,k1,k2");
  long rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 3000);
  const auto j = nlohmann::json::parse(Slurp(metrics));
  EXPECT_EQ(j["scenario"], "paper-circle");
  EXPECT_EQ(j["switching"], "sat");
  EXPECT_FALSE(j["metrics"]["diverged"].get<bool>());
  for (const char* fig : {"trajectory.png", "errors.png", "gains.png", "sliding.png", "torques.png"}) {
    const fs::path p = fs::path(plots) / fig;
    ASSERT_TRUE(fs::exists(p)) << p;
    std::ifstream png(p, std::ios::binary);
    char magic[4] = {};
    png.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  }
  // No temporary files are left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(CliTest, GainsFileChangesTheController) {
  const std::string gains = Write("g.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "tanh", "width": 0.05})");
  const std::string m1 = (dir_ / "a.json").string(), m2 = (dir_ / "b.json").string();
  ASSERT_EQ(Run("simulate --set simulation.duration=5 --metrics " + m1).code, 0);
  ASSERT_EQ(Run("simulate --set simulation.duration=5 --gains " + gains + " --metrics " + m2).code, 0);
  const auto a = nlohmann::json::parse(Slurp(m1)), b = nlohmann::json::parse(Slurp(m2));
  EXPECT_EQ(b["switching"], "tanh");
  // A key the gain set does not know is refused, with the nearest one.
  const std::string typo = Write("typo.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "tanh", "width": 0.05, "gama": [1, 1]})");
  const Result bad = Run("simulate --gains " + typo);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("unknown key 'gama' in the asmc gain set; did you mean 'gamma'?"), std::string::npos)
      << bad.err;
  EXPECT_LT(b["metrics"]["convergence"].get<double>(),
            a["metrics"]["convergence"].get<double>());
}

struct BadInput {
  const char* name;
  const char* yaml;    // scenario file content, or nullptr to use `args` alone
  const char* args;    // extra arguments
  const char* expect;  // substring of the error line
};

void PrintTo(const BadInput& b, std::ostream* os) { *os << b.name; }

class CliBadInputTest : public CliTest, public ::testing::WithParamInterface<BadInput> {};

TEST_P(CliBadInputTest, OneLineNonZeroExitNothingWritten) {
  const BadInput& c = GetParam();
  std::vector<std::string> inputs;
  std::string args = "simulate";
  if (c.yaml) {
    const std::string path = Write("bad.yaml", c.yaml);
    inputs.push_back(path);
    args += " --scenario " + path;
  }
  args += std::string(" ") + c.args;
  args += " --out " + (dir_ / "run.csv").string() + " --metrics " + (dir_ / "m.json").string() + " --plot " +
          (dir_ / "plots").string();
  const Result r = Run(args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("asmc: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
  EXPECT_TRUE(Outputs(inputs).empty()) << Outputs(inputs).front();
}

// A mistyped subcommand is named with the nearest one; a control character
// from the command line is shown as an escape, so the error stays one line.
TEST_F(CliTest, MistypedSubcommandNamesTheNearest) {
  Result r = Run("simulat");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown subcommand 'simulat'; did you mean 'simulate'?"), std::string::npos) << r.err;
  r = Run("simulate --set \"$(printf 'plant.m_cc\\r=3')\"");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("m_cc\\r"), std::string::npos) << r.err;
}

// The key tables the program prints are the docs' own: the scenario's, and
// each config's from its schema (identify's through the identify module,
// as an installed asmc reads it).
TEST_F(CliTest, TheKeyTablesItPrintsAreTheDocs) {
  std::vector<std::pair<std::string, std::string>> tables = {
      {"", "docs/scenario.md"}, {" --config identify", "docs/identification.md"}};
#ifdef ASMC_WITH_TUNING
  tables.push_back({" --config tune", "docs/tuning.md"});
  tables.push_back({" --config stress", "docs/tuning.md"});
#endif
  for (const auto& [config, doc] : tables) {
    const Result r = Run("scenarios --keys --markdown" + config);
    ASSERT_EQ(r.code, 0) << config << ": " << r.err;
    EXPECT_GT(std::count(r.out.begin(), r.out.end(), '\n'), 8) << config << ": " << r.out;
    EXPECT_NE(Slurp(std::string(ASMC_SOURCE_DIR) + "/" + doc).find(r.out), std::string::npos)
        << doc << " differs from `asmc scenarios --keys --markdown" << config << "`";
  }
}

// asmc declares only the options of the subcommand named on its command
// line: the top-level help still lists every subcommand, each subcommand's
// help its own options, and a subcommand's name given as an option's value
// does not stop the run it belongs to.
TEST_F(CliTest, HelpListsEverySubcommandAndEachItsOwnOptions) {
  const Result top = Run("--help");
  ASSERT_EQ(top.code, 0) << top.err;
  std::vector<std::pair<std::string, std::string>> own = {
      {"simulate", "--record-log"}, {"reproduce", "--sat-width"}, {"scenarios", "--show"}, {"report", "--validation"},
      {"excite", "--scenario-out"}};
#ifdef ASMC_WITH_TUNING
  own.insert(own.end(),
             {{"tune", "--pareto-points"}, {"validate", "--long-members"}, {"stress", "--sampled-seed"}});
#endif
#ifdef ASMC_WITH_IDENTIFICATION
  own.push_back({"identify", "--determined-threshold"});
#endif
  for (const auto& [name, option] : own) {
    EXPECT_NE(top.out.find("\n  " + name + " "), std::string::npos) << name << " missing from:\n" << top.out;
    EXPECT_EQ(top.out.find(option), std::string::npos) << option << " in the top-level help";
    const Result sub = Run(name + " --help");
    EXPECT_EQ(sub.code, 0) << name << ": " << sub.err;
    EXPECT_NE(sub.out.find(option), std::string::npos) << name << " --help lacks " << option << ":\n"
                                                       << sub.out;
    for (const auto& [other, other_option] : own)
      if (other != name) {
        EXPECT_EQ(sub.out.find(other_option), std::string::npos) << name << " --help shows " << other_option;
      }
  }
  // "--metrics tune": a file named like a subcommand, in the test's folder.
  const Result run = Run("simulate --quiet --set simulation.duration=1 --metrics tune", true);
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_TRUE(fs::exists(dir_ / "tune"));
}

// All outputs or none: when the figures cannot be drawn (no gnuplot on the
// PATH), the log and the metrics finished before them are not left either.
TEST_F(CliTest, AFailedFigureLeavesNoOtherOutput) {
  const std::string err = (dir_ / "err.txt").string(), code = (dir_ / "code.txt").string();
  const std::string cmd = "sh -c 'PATH=/nonexistent " + std::string(ASMC_BINARY) + " simulate --out " +
                          (dir_ / "run.csv").string() + " --metrics " + (dir_ / "m.json").string() + " --plot " +
                          (dir_ / "figs").string() + " 2>" + err + "; echo $? > " + code + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(Slurp(code), "2\n");
  const std::string message = Slurp(err);
  EXPECT_NE(message.find("gnuplot: not found"), std::string::npos) << message;
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
  for (const auto& e : fs::recursive_directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "err.txt" || name == "code.txt" || e.is_directory()) << "left behind: " << e.path();
  }
}

// A full disk: the system's reason, one line, exit 2, nothing left (a
// 64 KiB tmpfs holds none of a 30 s run's log; mounting it needs root).
TEST_F(CliTest, AFullDiskReportsTheSystemsReason) {
  const fs::path full = dir_ / "full";
  fs::create_directories(full);
  if (std::system(("mount -t tmpfs -o size=64k tmpfs " + full.string() + " 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  const Result r = Run("simulate --out " + (full / "run.csv").string() + " --metrics " + (full / "m.json").string());
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(full)) left.push_back(e.path().string());
  EXPECT_EQ(std::system(("umount " + full.string()).c_str()), 0);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("run.csv: cannot write output (No space left on device)"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(left.empty()) << left.front();
}

// Outputs are checked before any work: two outputs on one path, a folder
// given for a file, a file given for a folder, a path under a file; one
// line naming the flag, exit 2, nothing written.
TEST_F(CliTest, OutputPathsAreCheckedBeforeAnyWork) {
  const std::string csv = (dir_ / "run.csv").string(), folder = dir_.string();
  const std::string file = Write("a-file.txt", "x");
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"simulate --out " + csv + " --metrics " + csv, "--metrics: '" + csv + "' is also the path of --out"},
      {"simulate --out " + csv + " --metrics " + folder, "--metrics: '" + folder + "' is a folder"},
      {"simulate --out " + csv + " --plot " + file, "--plot: '" + file + "' is a file"},
      {"simulate --out " + file + "/run.csv", "is a file, not a folder"},
#ifdef ASMC_WITH_TUNING
      {std::string("tune ") + "--set simulation.duration=3" + " --budget 2 --out " + csv + " --trace " + file + "/t.csv",
       "--trace: '" + file + "/t.csv'"},
      {std::string("tune ") + "--set simulation.duration=3" + " --budget 2 --out ''", "--out: must not be empty"},
      {std::string("tune ") + "--set simulation.duration=3" + " --budget 2 --out " + csv + " --checkpoint " + csv,
       "--checkpoint: '" + csv + "' is also the path of --out"},
#endif
  };
  for (const Case& c : cases) {
    const Result r = Run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(Outputs({file}).size(), 0u) << c.args << ": " << Outputs({file}).front();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, CliBadInputTest,
    ::testing::Values(
        BadInput{"MissingScenario", nullptr, "--scenario /nonexistent/s.yaml",
                 "/nonexistent/s.yaml: no such scenario file"},
        BadInput{"YamlSyntax", "plant: {m_c: 3\n", "", "YAML syntax error"},
        BadInput{"UnknownKey", "plant:\n  I_zz: 3\n", "",
                 "unknown key 'plant.I_zz'; did you mean 'plant.I_zzc'?"},
        BadInput{"NegativeMass", "plant: {m_c: -1}\n", "",
                 "bad.yaml: plant.m_c: must be a finite number >= 0.001, at most 1e+06 (got -1)"},
        BadInput{"ZeroInertia", "nominal: {I_zzc: 0}\n", "", "nominal.I_zzc: must be a finite number >= 1e-06"},
        BadInput{"ZeroRadius", "plant: {r: 0}\n", "", "plant.r: must be a finite number >= 0.001"},
        BadInput{"ZeroPeriod", nullptr, "--set simulation.control_period=0",
                 "--set: simulation.control_period: must be a finite number > 0"},
        BadInput{"ZeroDuration", nullptr, "--set simulation.duration=0",
                 "--set: simulation.duration: must be a finite number > 0"},
        BadInput{"ZeroTrajectoryPeriod", "trajectory: {period: -30}\n", "",
                 "trajectory.period: must be a finite number > 0"},
        BadInput{"ZeroLookAhead", "plant: {d: 0}\n", "",
                 "plant.d: must be a finite non-zero number (at d = 0 the decoupling matrix J is singular)"},
        BadInput{"NaN", nullptr, "--set plant.I_yy=.nan", "--set: plant.I_yy: must be a finite number"},
        BadInput{"KminAboveKmax", nullptr, "--set controller.k_min=[30,20]",
                 "--set: controller.k_min[0]: must not exceed k_max[0]"},
        BadInput{"BadSwitching", nullptr, "--set controller.switching=signum",
                 "controller.switching: must be one of sign, sat, tanh"},
        BadInput{"MissingGains", nullptr, "--gains /nonexistent/g.json",
                 "/nonexistent/g.json: cannot read gain file"},
        BadInput{"DeviceAsScenario", nullptr, "--scenario /dev/zero",
                 "/dev/zero: cannot read scenario file: not a regular file"},
        BadInput{"DeviceAsGains", nullptr, "--gains /dev/zero", "/dev/zero: cannot read gain file: not a regular file"},
        BadInput{"RecordLogIsAFolder", nullptr, "--record-log /tmp",
                 "--record-log: '/tmp' is a folder; give a file name"},
        BadInput{"DuplicateKey", "plant:\n  m_c: 3\n  m_c: 4\n", "", "bad.yaml:3: key 'plant.m_c' is given twice"},
        BadInput{"InvalidUtf8", "name: \"\xff\xfe\"\n", "", "bad.yaml:1: not valid UTF-8 text"},
        BadInput{"SetASection", nullptr, "--set plant=3", "--set: 'plant' is a section, not a value"}),
    [](const ::testing::TestParamInfo<BadInput>& p) { return std::string(p.param.name); });

TEST_F(CliTest, ScenariosListAndShow) {
  Result r = Run("scenarios");
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(r.out, "paper-circle\npaper-infinity\n");
  r = Run("scenarios --show paper-circle");
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("type: circle"), std::string::npos);
  r = Run("scenarios --show nope");
  EXPECT_EQ(r.code, 2);
}

TEST_F(CliTest, DivergedRunIsReportedNotCrashed) {
  const std::string m = (dir_ / "m.json").string();
  const Result r =
      Run("simulate --set simulation.torque_limit=0.5 --set simulation.divergence_bound=0.8 "
          "--set trajectory.type=circle --metrics " +
          m);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("diverged"), std::string::npos);
  const auto j = nlohmann::json::parse(Slurp(m));
  EXPECT_TRUE(j["metrics"]["diverged"].get<bool>());
}

#ifdef ASMC_WITH_TUNING
// Tuning and validation end to end, on a short scenario so it takes seconds.
constexpr const char* kShort = "--set simulation.duration=3";

// One page per job: tune --report, validate --report and `asmc report` of
// both, rendered by headless Chromium (Debian's, which
// scripts/install_deps.sh installs): each page is self-contained (inline
// SVG, no script, nothing loaded), not blank, and its rendered text holds
// the documents' key numbers.
// A document with parts missing or of the wrong type (a gain file written by
// hand) still gives a page: what is not there shows as "-", nothing crashes.
TEST_F(CliTest, ReportOfSparseOrOddDocumentsIsStillAPage) {
  const std::vector<std::pair<std::string, std::string>> docs = {
      {"--gains", R"({"controller_type": "asmc"})"},
      {"--gains", R"({"controller_type": 5, "variables": [1, {"at_bound": 3}], "findings": [1, "x"],
                      "recommendation": {"candidates": [2]}, "nested": {"law": []}})"},
      {"--validation", R"({"gains": {}})"},
      {"--validation", R"({"gains": {"metrics": 5, "label": 3}, "baselines": [1, {"objective": "x"}]})"},
      {"--stress", R"({"worst": 7, "sampled": []})"},
      {"--params", R"({"parameters": {"a": 1, "b": {"free": true}}, "validation": {"logs": 3},
                       "prediction": {"logs": [{"horizons": [{"samples": "x"}]}]}})"}};
  int k = 0;
  for (const auto& [flag, text] : docs) {
    const std::string doc = Write("doc" + std::to_string(k) + ".json", text);
    const std::string page = (dir_ / ("page" + std::to_string(k++) + ".html")).string();
    const Result r = Run("report " + flag + " " + doc + " --out " + page);
    ASSERT_EQ(r.code, 0) << flag << " " << text << "\n" << r.err;
    const std::string html = Slurp(page);
    EXPECT_NE(html.find("<h1>asmc report"), std::string::npos) << text;
    EXPECT_NE(html.find("</html>"), std::string::npos) << text;
  }
}

TEST_F(CliTest, ReportsRenderInHeadlessChromiumWithTheirNumbers) {
  const std::string g = (dir_ / "g.json").string(), v = (dir_ / "v.json").string();
  const std::string tune_page = (dir_ / "tune.html").string(), page = (dir_ / "report.html").string();
  ASSERT_EQ(Run(std::string("tune ") + kShort + " --budget 8 --ensemble 2 --seed 4 --quiet --out " + g +
                " --report " + tune_page).code, 0);
  ASSERT_EQ(Run("validate --gains " + g + " --ensemble 20 --seed 9 --baseline scenario --quiet --out " + v +
                " --report " + (dir_ / "v.html").string()).code, 0);
  const Result r = Run("report --gains " + g + " --validation " + v + " --out " + page);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const std::string& p : {tune_page, page, (dir_ / "v.html").string()}) {
    const std::string html = Slurp(p);
    EXPECT_NE(html.find("<svg"), std::string::npos) << p;
    for (const char* external : {"<script", "src=", "href=", "<link"})
      EXPECT_EQ(html.find(external), std::string::npos) << p << " has " << external;
  }
  const std::string browser = "chromium";
  ASSERT_EQ(std::system(("command -v " + browser + " >/dev/null").c_str()), 0)
      << "chromium is not installed: scripts/install_deps.sh installs it";
  auto render = [&](const std::string& html, const std::string& stem) {
    const std::string base = browser + " --headless --no-sandbox --disable-gpu --user-data-dir=" +
                             (dir_ / "chrome").string() + " --window-size=1100,2400 ";
    const std::string shot = (dir_ / (stem + ".png")).string(), dom = (dir_ / (stem + ".dom")).string();
    EXPECT_EQ(std::system((base + "--screenshot=" + shot + " file://" + html + " >/dev/null 2>&1").c_str()), 0);
    EXPECT_EQ(std::system((base + "--dump-dom file://" + html + " >" + dom + " 2>/dev/null").c_str()), 0);
    return std::make_pair(fs::exists(shot) ? fs::file_size(shot) : 0, Slurp(dom));
  };
  const auto [blank_size, blank_dom] = render(Write("blank.html", "<!DOCTYPE html><html><body></body></html>"), "blank");
  const auto [size, dom] = render(page, "report");
  ASSERT_GT(blank_size, 0u);
  EXPECT_GT(size, 4 * blank_size) << "the rendered page is as plain as a blank one";
  const auto gains = nlohmann::json::parse(Slurp(g)), val = nlohmann::json::parse(Slurp(v));
  for (const std::string& number :
       {asmc::FormatNumber(gains["objective"]["value"].get<double>(), 4),
        asmc::FormatNumber(val["gains"]["objective"]["value"].get<double>(), 4),
        asmc::FormatNumber(val["baselines"][0]["objective"]["value"].get<double>(), 4),
        asmc::FormatNumber(gains["variables"][0]["value"].get<double>(), 5)})
    EXPECT_NE(dom.find(number), std::string::npos) << number << " is not in the rendered page";
  EXPECT_NE(dom.find("Validation on 20 held-out members"), std::string::npos);
  EXPECT_NE(dom.find("Gain set: asmc on paper-infinity"), std::string::npos);
  // The job's own page echoes how it was run, each option with its value.
  const std::string own = Slurp(tune_page);
  EXPECT_NE(own.find("How it was run: asmc tune"), std::string::npos);
  for (const char* row : {"<td>--budget</td><td>8</td>", "<td>--seed</td><td>4</td>", "<td>--quiet</td><td>on</td>"})
    EXPECT_NE(own.find(row), std::string::npos) << row;
}

// Progress is for a person at a terminal: under a pseudo-terminal (script)
// a long simulate, validate or hil draws its line (work done of all, the
// rate, the time left); without a terminal, or under -q, nothing of it.
TEST_F(CliTest, ProgressShowsOnATerminalOnlyAndNeverUnderQuiet) {
  const std::string g = (dir_ / "g.json").string();
  ASSERT_EQ(Run(std::string("tune ") + kShort + " --budget 4 --ensemble 2 --no-nested --quiet --out " + g).code, 0);
  auto on_terminal = [&](const std::string& args) {
    return RunShell("script -qec '" + std::string(ASMC_BINARY) + " " + args + "' /dev/null");
  };
  const std::vector<std::pair<std::string, std::string>> jobs = {
      {"simulate", "simulate --set simulation.duration=10000"},  // 10 million steps, about a second
      {"validate", "validate --gains " + g + " --seed 9 --ensemble 60"},
      {"hil", "hil --gains " + g + " --duration 1 --out " + (dir_ / "hil.json").string()},
      {"tune", std::string("tune ") + kShort + " --budget 200 --ensemble 8 --no-nested --out " + (dir_ / "t.json").string()}};
  for (const auto& [label, args] : jobs) {
    Result r = on_terminal(args);
    ASSERT_EQ(r.code, 0) << label << ": " << r.out << r.err;
    if (label == "tune") EXPECT_NE(r.out.find("tune: evaluation 1 (stage 0): best"), std::string::npos) << r.out;
    const std::size_t line = r.out.rfind("\r" + label + ": [");  // the last line drawn
    ASSERT_NE(line, std::string::npos) << label << " drew no progress line on a terminal: " << r.out;
    const std::string drawn = r.out.substr(line, r.out.find('\r', line + 1) - line);
    EXPECT_NE(drawn.find("/s"), std::string::npos) << drawn;
    EXPECT_NE(drawn.find("s left"), std::string::npos) << drawn;
    r = on_terminal(args + " --quiet");
    EXPECT_EQ(r.code, 0) << label;
    EXPECT_EQ(r.out.find(label + ": ["), std::string::npos) << label << " under -q: " << r.out;
    r = Run(args);
    EXPECT_EQ(r.code, 0) << label;
    EXPECT_EQ(r.err.find(label + ": ["), std::string::npos) << label << " without a terminal: " << r.err;
    // Without a terminal, a whole line every ASMC_PROGRESS_EVERY seconds
    // (5 by default), and none under -q.
    if (label == "validate") continue;  // too short for a line
    r = RunShell("ASMC_PROGRESS_EVERY=0.05 " + std::string(ASMC_BINARY) + " " + args);
    EXPECT_EQ(r.code, 0) << label;
    // The meter's lines are "LABEL: N of M ..."; a new best's line is for
    // the terminal only.
    auto meter_lines = [&label = label](const std::string& text) {
      std::vector<std::string> found;
      std::istringstream in(text);
      for (std::string l; std::getline(in, l);)
        if (l.rfind(label + ": ", 0) == 0 && l.size() > label.size() + 2 &&
            std::isdigit(static_cast<unsigned char>(l[label.size() + 2])))
          found.push_back(l);
      return found;
    };
    const std::vector<std::string> printed = meter_lines(r.err);
    ASSERT_FALSE(printed.empty()) << label << " printed no progress line into a file: " << r.err;
    EXPECT_NE(printed.front().find(" of "), std::string::npos) << printed.front();
    EXPECT_NE(printed.front().find("s left after"), std::string::npos) << printed.front();
    EXPECT_EQ(r.err.find(label + ": evaluation "), std::string::npos) << label << ": a best's line in a file: " << r.err;
    r = RunShell("ASMC_PROGRESS_EVERY=0.05 " + std::string(ASMC_BINARY) + " " + args + " --quiet");
    EXPECT_EQ(r.err.find(label + ": "), std::string::npos) << label << " under -q: " << r.err;
    // ASMC_PROGRESS_EVERY=0: no meter line at all, a transcript the same on every run.
    r = RunShell("ASMC_PROGRESS_EVERY=0 " + std::string(ASMC_BINARY) + " " + args);
    EXPECT_EQ(r.code, 0) << label;
    EXPECT_TRUE(meter_lines(r.err).empty()) << label << ": " << meter_lines(r.err).front();
  }
}

#ifdef ASMC_WITH_IDENTIFICATION
// Input design: the input excite writes stays within the torque limit, and
// beats the scenario's own record input by its Fisher information; a log
// recorded with it (speed noise 0.02 rad/s) is identified with every base
// parameter's 95 % interval holding the truth.
TEST_F(CliTest, AnExcitationWithinTheLimitMakesEveryParameterRecoverable) {
  const std::string ex = (dir_ / "ex.csv").string(), sc = (dir_ / "ex.json").string(),
                    log = (dir_ / "log.csv").string(), params = (dir_ / "p.json").string();
  const std::string plant = " --set plant.friction=tanh --set plant.coulomb_width=0.01";
  Result r = Run("excite --torque-limit 60 --speed-limit 40 --duration 40 --rate 200 --out " + ex +
                 " --scenario-out " + sc + plant);
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream rows(Slurp(ex));
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "t,tau1,tau2");
  int n = 0;
  double peak = 0.0;
  for (; std::getline(rows, line); ++n) {
    double t = 0, a = 0, b = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &t, &a, &b), 3) << line;
    peak = std::max({peak, std::abs(a), std::abs(b)});
  }
  EXPECT_EQ(n, 8000);
  EXPECT_LE(peak, 60.0 + 1e-6);
  double design = 0, reference = 0;
  ASSERT_EQ(std::sscanf(r.out.substr(r.out.find("information ")).c_str(), "information %lf (the default multisine: %lf",
                        &design, &reference), 2) << r.out;
  EXPECT_GT(design, reference);
  ASSERT_EQ(Run("simulate --scenario " + sc + " --record-log " + log + " --set record.speed_noise=0.02 -q").code, 0);
  r = Run("identify " + log + " --holdout 0.25 --out " + params + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(params));
  asmc::PlatformParams truth = asmc::PaperScenario(asmc::TrajectoryType::kInfinity).plant;
  const auto m = asmc::MakeWheelModel(truth);
  const std::map<std::string, double> expected = {{"H_sum", m.h11 + m.h12}, {"H_diff", m.h11 - m.h12},
                                                  {"F_v1", truth.F_v[0]},   {"F_v2", truth.F_v[1]},
                                                  {"F_s1", truth.F_s[0]},   {"F_s2", truth.F_s[1]}};
  for (const auto& [name, value] : expected) {
    const auto& ci = j["parameters"][name]["ci95"];
    EXPECT_LE(ci[0].get<double>(), value) << name;
    EXPECT_GE(ci[1].get<double>(), value) << name;
  }
}
#endif

#ifdef ASMC_WITH_IDENTIFICATION
// Calibrated uncertainty: 96 logs of the paper's plant, recorded with three
// excitations (multisine, chirp, PRBS) and two measurement chains (speed
// noise 0.02 rad/s; 4096-tick encoders with 0.5 N m torque noise), 16 seeds
// each, 10 s at 1 kHz, each fitted by the default identify. Each 95 %
// interval must hold the truth in 90-99 % of the fits over all parameters
// (576 intervals: a binomial sd of 0.9 %) and in at least 85 % for each
// parameter (96 intervals), and a parameter within 1 % of its truth on
// every log is never reported "not determined". docs/identification.md
// ("Coverage") gives the figures.
TEST_F(CliTest, IdentifiedIntervalsCoverTheTruth) {
  const asmc::PlatformParams plant = asmc::PaperScenario(asmc::TrajectoryType::kInfinity).plant;
  const auto m = asmc::MakeWheelModel(plant);
  const std::map<std::string, double> truth = {{"H_sum", m.h11 + m.h12}, {"H_diff", m.h11 - m.h12},
                                               {"F_v1", plant.F_v[0]},   {"F_v2", plant.F_v[1]},
                                               {"F_s1", plant.F_s[0]},   {"F_s2", plant.F_s[1]}};
  std::string jobs;
  std::vector<std::string> fits;
  for (const char* excitation : {"multisine", "chirp", "prbs"})
    for (const char* chain : {"--set record.speed_noise=0.02",
                              "--set record.encoder_counts=4096 --set record.torque_noise=0.5"})
      for (int seed = 1; seed <= 16; ++seed) {
        const std::string stem = (dir_ / (std::string(excitation) + "-" + std::to_string(fits.size()))).string();
        jobs += std::string(ASMC_BINARY) + " simulate -q --record-log " + stem + ".csv --set record.duration=10 " +
                "--set record.excitation=" + excitation + " --set record.seed=" + std::to_string(seed) + " " + chain +
                " && " + ASMC_BINARY + " identify -q " + stem + ".csv --out " + stem + ".json\n";
        fits.push_back(stem + ".json");
      }
  const std::string list = Write("jobs.txt", jobs);
  const Result r = RunShell("xargs -P 2 -I{} -d '\\n' sh -c '{}' < " + list);
  ASSERT_EQ(r.code, 0) << r.err;
  std::map<std::string, int> covered, flagged;
  std::map<std::string, double> worst;  // the largest relative error over the logs
  int all = 0, total = 0, close = 0, close_flagged = 0;
  for (const std::string& fit : fits) {
    const auto j = nlohmann::json::parse(Slurp(fit));
    for (const auto& [name, value] : truth) {
      const auto& p = j["parameters"][name];
      const double lo = p["ci95"][0].get<double>(), hi = p["ci95"][1].get<double>(), v = p["value"].get<double>();
      const bool in = lo <= value && value <= hi, determined = p["determined"].get<bool>();
      covered[name] += in;
      all += in;
      ++total;
      flagged[name] += !determined;
      worst[name] = std::max(worst[name], std::abs(v - value) / std::abs(value));
      if (std::abs(v - value) <= 0.01 * std::abs(value)) {
        ++close;
        close_flagged += !determined;
      }
    }
  }
  const double share = static_cast<double>(all) / total;
  std::cout << "coverage of the 95 % intervals: " << all << " of " << total;
  for (const auto& [name, n] : covered) std::cout << "; " << name << " " << n;
  std::cout << " (of " << fits.size() << "); within 1 %: " << close << ", of them not determined: " << close_flagged
            << "\n";
  EXPECT_GE(share, 0.90) << all << " of " << total;
  EXPECT_LE(share, 0.99) << all << " of " << total;
  for (const auto& [name, n] : covered) {
    EXPECT_GE(n, 82) << name << ": " << n << " of " << fits.size();
    // Within 1 % of its truth on every log: never "not determined".
    if (worst[name] <= 0.01) EXPECT_EQ(flagged[name], 0) << name;
  }
  // And an estimate within 1 % is hardly ever flagged on any log (the
  // refits of a chirp's blocks, each without a band of it, may disagree).
  EXPECT_LE(close_flagged, close / 50) << close_flagged << " of " << close << " estimates within 1 % flagged";
}
#endif

// A log longer than identify takes is refused before it is parsed, by its
// row count, naming the limit; nothing is written.
TEST_F(CliTest, IdentifyRefusesALogBeyondItsLimitBeforeParsingIt) {
  std::string text = "t,omega1,omega2,tau1,tau2\n";
  text.reserve(12 * 500002);
  for (int k = 0; k <= 500000; ++k) text += "0,1,1,1,1\n";
  const std::string log = Write("long.csv", text);
  const Result r = Run("identify " + log + " --out " + (dir_ / "p.json").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("long.csv: a log of 500002 rows, above the 500000 a log may have"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "p.json"));
}

// excite --config: the robot an identification config describes (its
// geometry, Coulomb width, parameter values and limits) is the plant; a log
// recorded with the input on that robot identifies it, with the same config.
TEST_F(CliTest, AnExcitationForTheRobotOfAnIdentifyConfigMakesItsParametersRecoverable) {
  const std::string config = Write("robot.yaml",
                                   "wheel_radius: 0.2\nhalf_track: 0.4\ncoulomb_width: 0.05\n"
                                   "torque_limit: 25\nspeed_limit: 12\nparameters:\n"
                                   "  H_sum: {value: 1.8}\n  H_diff: {value: 0.6}\n  F_v1: {value: 0.4}\n"
                                   "  F_v2: {value: 0.5}\n  F_s1: {value: 1.2}\n  F_s2: {value: 1.0}\n");
  const std::string ex = (dir_ / "ex.csv").string(), sc = (dir_ / "ex.json").string(),
                    log = (dir_ / "log.csv").string(), params = (dir_ / "p.json").string();
  Result r = Run("excite --config " + config + " --duration 40 --rate 200 --out " + ex + " --scenario-out " + sc);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("excitation for the robot of " + config + " within 25 N m"), std::string::npos) << r.out;
  const auto scenario = nlohmann::json::parse(Slurp(sc));
  EXPECT_EQ(scenario["plant"]["r"], 0.2);
  EXPECT_EQ(scenario["plant"]["b"], 0.4);
  ASSERT_EQ(Run("simulate --scenario " + sc + " --record-log " + log + " --set record.speed_noise=0.02 -q").code, 0);
  // Within both limits on the robot itself.
  std::istringstream rows(Slurp(log));
  std::string line;
  std::getline(rows, line);
  ASSERT_EQ(line.rfind("t,theta1,theta2,omega1,omega2,tau1,tau2", 0), 0U) << line;
  double peak_tau = 0.0, peak_omega = 0.0;
  while (std::getline(rows, line)) {
    double t = 0, q1 = 0, q2 = 0, w1 = 0, w2 = 0, a = 0, b = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &t, &q1, &q2, &w1, &w2, &a, &b), 7) << line;
    peak_tau = std::max({peak_tau, std::abs(a), std::abs(b)});
    peak_omega = std::max({peak_omega, std::abs(w1), std::abs(w2)});
  }
  EXPECT_LE(peak_tau, 25.0 + 1e-6);
  EXPECT_LE(peak_omega, 12.0 + 0.1);  // the speed noise on top of the limit
  EXPECT_GT(peak_omega, 6.0);         // and the limit is used
  r = Run("identify " + log + " --config " + config + " --out " + params + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(params));
  const std::map<std::string, double> truth = {{"H_sum", 1.8}, {"H_diff", 0.6}, {"F_v1", 0.4},
                                               {"F_v2", 0.5},  {"F_s1", 1.2},   {"F_s2", 1.0}};
  for (const auto& [name, value] : truth) {
    const auto& ci = j["parameters"][name]["ci95"];
    EXPECT_LE(ci[0].get<double>(), value) << name;
    EXPECT_GE(ci[1].get<double>(), value) << name;
  }
  // One robot at a time, and a limit to design within.
  r = Run("excite --config " + config + " --plant " + params + " --out " + ex);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--config: cannot be used with --plant"), std::string::npos) << r.err;
  const std::string bare = Write("bare.yaml", "wheel_radius: 0.2\n");
  r = Run("excite --config " + bare + " --out " + ex);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--torque-limit: " + bare + " gives no torque_limit"), std::string::npos) << r.err;
}

// identify names the parameters the logs leave undetermined and a command
// that designs an input for them, for the robot as identified, at the logs'
// rate; that command runs as printed and keeps the limits the file records.
// Without its cap the Husky's turning inertia runs to infinity and the fit
// is rank deficient, with no covariance: the spread is then reported
// without a comparison to a local error that does not exist, and params.json
// has no interval.
TEST_F(CliTest, ARankDeficientFitReportsTheSpreadWithoutALocalError) {
  const std::string data = std::string(ASMC_SOURCE_DIR) + "/data/borealtc-husky/FLOORING/";
  const std::string params = (dir_ / "rank.json").string();
  const Result r = Run("identify " + data + "pro_00.csv " + data + "pro_01.csv --config " +
                       std::string(ASMC_SOURCE_DIR) + "/scenarios/identify/husky.yaml --bound H_diff=1e-9:1e300 --out " +
                       params);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("H_diff has no effect on the data"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("The problem is rank deficient"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("spread: 2 leave-one-log-out refits"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no local error"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("x the local 0)"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(Slurp(params));
  EXPECT_TRUE(j["identifiability"]["rank_deficient"].get<bool>());
}

// A start that spends its iterations sliding a parameter towards infinity
// is named, with the remedy; the Husky config's cap on H_diff ends the
// slide at the bound, and the note with it.
TEST_F(CliTest, AParameterThatGrowsWithoutBoundIsNamedWithItsRemedy) {
  std::string logs;
  for (int k = 0; k < 10; ++k)
    logs += std::string(ASMC_SOURCE_DIR) + "/data/borealtc-husky/FLOORING/pro_0" + std::to_string(k) + ".csv ";
  const std::string base = "identify " + logs + "--config " + std::string(ASMC_SOURCE_DIR) +
                           "/scenarios/identify/husky.yaml --spread none --starts 1 --out ";
  Result r = Run(base + (dir_ / "free.json").string() + " --bound H_diff=1e-9:1e300");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("note: H_diff grows without bound: in 1 of 2 output-error starts the fit spent its 200 "
                       "iterations while H_diff rose tenfold or more"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("Bound it (--bound H_diff=LO:HI, or parameters.H_diff.max in the config) or fix it."),
            std::string::npos);
  r = Run(base + (dir_ / "capped.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("grows without bound"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("note: H_diff sits at its bound 100000"), std::string::npos) << r.out;
}

TEST_F(CliTest, AnUndeterminedParameterPointsToAnExcitationThatRuns) {
  const std::string data = std::string(ASMC_SOURCE_DIR) + "/data/borealtc-husky/FLOORING/";
  const std::string params = (dir_ / "h2.json").string();
  Result r = Run("identify " + data + "pro_00.csv " + data + "pro_03.csv --config " + std::string(ASMC_SOURCE_DIR) +
                 "/scenarios/identify/husky.yaml --spread none --out " + params);
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_NE(r.out.find("not determined by these data: "), std::string::npos) << r.out;
  const std::string cue = "an input that determines them: asmc ";
  const std::size_t at = r.out.find(cue);
  ASSERT_NE(at, std::string::npos) << r.out;
  std::string command = r.out.substr(at + cue.size(), r.out.find(" (docs/", at) - at - cue.size());
  EXPECT_EQ(command, "excite --plant " + params + " --rate 6.5 --duration 60 --out excitation.csv");
  command.replace(command.find("excitation.csv"), 14, (dir_ / "excitation.csv").string());
  r = Run(command);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(params));
  const double torque = j["limits"]["torque"]["value"], speed = j["limits"]["speed"]["value"];
  EXPECT_NE(r.out.find("excitation for the robot of " + params + " within " + asmc::FormatNumber(torque) + " N m and " +
                       asmc::FormatNumber(speed) + " rad/s, 60 s at 6.5 Hz"),
            std::string::npos)
      << r.out;
  std::istringstream rows(Slurp((dir_ / "excitation.csv").string()));
  std::string line;
  std::getline(rows, line);
  int n = 0;
  for (; std::getline(rows, line); ++n) {
    double t = 0, a = 0, b = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &t, &a, &b), 3) << line;
    EXPECT_LE(std::max(std::abs(a), std::abs(b)), torque * (1 + 1e-8));  // the CSV keeps 9 digits
  }
  EXPECT_EQ(n, 390);
}

// A flag that stands for a config key is one fact: its help gives the key
// and the config's default, it refuses in the key's words, and it wins over
// the file, recorded in the gain file as the key's value.
TEST_F(CliTest, AFlagAndItsConfigKeyAreOneFact) {
  Result r = Run("tune --help");
  ASSERT_EQ(r.code, 0);
  const std::string budget = std::to_string(asmc::tuning::SearchOptions{}.budget);
  EXPECT_NE(r.out.find("(config key search.budget; default " + budget + ")"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(config key ensemble.size; default " + std::to_string(asmc::tuning::TuneOptions{}.members) +
                       ")"),
            std::string::npos);
  r = Run("stress --help");
  EXPECT_NE(r.out.find("(config key search.budget; default " + std::to_string(asmc::tuning::StressOptions{}.search.budget) +
                       ")"),
            std::string::npos) << r.out;
  const std::string zero = Write("zero.yaml", "search: {budget: 0}\n");
  const Result by_file = Run(std::string("tune ") + kShort + " --config " + zero + " --out " + (dir_ / "a.json").string());
  const Result by_flag = Run(std::string("tune ") + kShort + " --budget 0 --out " + (dir_ / "a.json").string());
  const std::string words = "must be a whole number in [1, 100000000] (got '0')";
  EXPECT_NE(by_file.err.find(zero + ": search.budget: " + words), std::string::npos) << by_file.err;
  EXPECT_NE(by_flag.err.find("--budget: " + words), std::string::npos) << by_flag.err;
  // The flag is applied after the file.
  const std::string five = Write("five.yaml", "search: {budget: 5, seed: 8}\nensemble: {size: 2}\n");
  const std::string g = (dir_ / "g.json").string();
  r = Run(std::string("tune ") + kShort + " --config " + five + " --budget 3 --no-nested --quiet --out " + g);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(g));
  EXPECT_EQ(j["tuning"]["search"]["budget"], 3);
  EXPECT_EQ(j["tuning"]["search"]["seed"], 8);
  EXPECT_EQ(j["evaluations"], 3);
  // Two flags that set one key differently are refused, in one line.
  r = Run(std::string("tune ") + kShort + " --nested --no-nested --out " + g);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--no-nested: contradicts --nested"), std::string::npos) << r.err;
}

TEST_F(CliTest, TuneThenValidateAgainstTheScenarioGains) {
  const std::string g = (dir_ / "g.json").string(), ck = (dir_ / "ck.json").string();
  Result r = Run(std::string("tune ") + kShort + " --budget 8 --ensemble 2 --seed 4 --out " + g +
                 " --checkpoint " + ck);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(g));
  for (const char* key :
       {"lambda", "gamma", "epsilon", "k_min", "k_max", "k_init", "switching", "width", "objective",
        "ensemble", "seed", "algorithm", "evaluations", "wall_time_s", "version"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["evaluations"], 16);  // asmc contains smc: two search jobs of 8 (nested, the default)
  EXPECT_EQ(j["nested"]["law"], "smc");
  EXPECT_EQ(j["seed"], 4);
  EXPECT_TRUE(j["objective"].contains("breakdown_of_mean"));
  const std::string trace = Slurp((dir_ / "g.trace.csv").string());
  EXPECT_EQ(std::count(trace.begin(), trace.end(), '\n'), 9);
  EXPECT_TRUE(fs::exists(dir_ / "g.trace.png"));
  EXPECT_TRUE(fs::exists(ck));

  const std::string rep = (dir_ / "rep.json").string();
  r = Run(std::string("validate ") + kShort + " --gains " + g +
          " --seed 9 --ensemble 5 --baseline scenario --out " + rep + " --plot " + (dir_ / "dist").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(fs::file_size(dir_ / "dist" / "distributions.png"), 10000u);
  const auto v = nlohmann::json::parse(Slurp(rep));
  EXPECT_EQ(v["gains"]["members"], 5);
  EXPECT_EQ(v["gains"]["label"], "gains (asmc, sat)");
  EXPECT_EQ(v["baseline"]["label"], "baseline 1 (scenario gains, asmc, sign)");
  EXPECT_TRUE(v["gains"].contains("failure_probability_bound"));
  EXPECT_TRUE(v["baseline"]["metrics"]["chattering"].contains("p90"));
  EXPECT_NE(r.out.find("baseline"), std::string::npos);

  // Another law, tuned from the same scenario, names itself in its gain file
  // and in the baseline labels.
  const std::string smc = (dir_ / "smc.json").string();
  r = Run(std::string("tune ") + kShort + " --controller smc --budget 8 --ensemble 2 --seed 4 --quiet --out " + smc);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(smc))["controller_type"], "smc");
  r = Run(std::string("validate ") + kShort + " --gains " + g + " --seed 9 --ensemble 3 --baseline " + smc +
          " --out " + rep);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(rep))["baseline"]["label"], "baseline 1 (smc.json, smc, sat)");

  // Validating on the tuning seed is not held out.
  r = Run(std::string("validate ") + kShort + " --gains " + g + " --seed 4 --ensemble 5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is the seed"), std::string::npos) << r.err;

  // A checkpoint made for another scenario is refused, and nothing is written.
  const std::string other = (dir_ / "other.json").string();
  r = Run(std::string("tune ") + kShort + " --budget 8 --ensemble 2 --seed 4 --scenario paper-circle --out " +
          other + " --checkpoint " + ck + " --resume");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("made for scenario 'paper-infinity'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(other));
}

// A checkpoint is tamper-evident: an edit that keeps it valid JSON breaks
// its checksum; an edit with the checksum made again is caught by the
// spot re-evaluation of the first, best, last and three drawn replays.
// Neither resume writes an output; the untouched checkpoint resumes to
// the uninterrupted result.
TEST_F(CliTest, EditedCheckpointIsRefusedOnResume) {
  const std::string g = (dir_ / "g.json").string(), ck = (dir_ / "ck.json").string();
  const std::string run = std::string("tune ") + kShort + " --budget 10 --ensemble 2 --seed 4 --quiet";
  Result r = Run(run + " --out " + g + " --checkpoint " + ck);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string original = Slurp(ck);
  const auto best = nlohmann::json::parse(Slurp(g))["objective"]["value"];
  auto edit = [&](bool forge) {
    auto j = nlohmann::json::parse(original);
    auto& records = j["jobs"][0];
    std::size_t worst = 0;
    for (std::size_t i = 0; i < records.size(); ++i)
      if (records[i]["penalised"].get<double>() > records[worst]["penalised"].get<double>()) worst = i;
    // The worst evaluation made the best: every pick of the spot check.
    records[worst]["cost"] = 1e-3;
    records[worst]["penalised"] = 1e-3;
    if (forge) {
      j.erase("checksum");
      j["checksum"] = asmc::app::Fingerprint(j);
    }
    std::ofstream(ck) << j.dump() << "\n";
  };
  const std::string resumed = (dir_ / "resumed.json").string();
  edit(false);
  r = Run(run + " --out " + resumed + " --checkpoint " + ck + " --resume");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("does not match its checksum"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(resumed));
  edit(true);
  r = Run(run + " --out " + resumed + " --checkpoint " + ck + " --resume");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("is recorded with cost 0.001"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(resumed));
  std::ofstream(ck) << original;
  r = Run(run + " --out " + resumed + " --checkpoint " + ck + " --resume");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(resumed))["objective"]["value"], best);
}

// Runs `asmc ARGS` in the background (stdout into BASE.out, stderr into BASE.err, a progress line
// every 0.02 s), waits until `ready(pid)` holds or the run ends, sends
// `sig` (SIGTERM) if it has not ended, and returns its exit status. The
// wait is for a state; its five-minute guard is a failure, not a verdict.
int TerminateWhen(const std::string& args, const std::string& base, const std::function<bool(int)>& ready,
                  int sig = SIGTERM) {
  const std::string pid = base + ".pid", code = base + ".code", err = base + ".err";
  std::remove(pid.c_str());
  std::remove(code.c_str());
  const std::string launch = "sh -c 'ASMC_PROGRESS_EVERY=0.02 " + std::string(ASMC_BINARY) + " " + args +
                             " >" + base + ".out 2>" + err + " & echo $! > " + pid + "; wait $!; echo $? > " + code + "' &";
  if (std::system(launch.c_str()) != 0) return -1;
  auto slurp = [](const std::string& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  auto ended = [&] { return !slurp(code).empty(); };
  auto pid_of = [&] { return std::atoi(slurp(pid).c_str()); };
  const auto guard = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (!ended() && !(pid_of() > 0 && ready(pid_of())) && std::chrono::steady_clock::now() < guard)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (!ended() && pid_of() > 0) (void)::kill(pid_of(), sig);
  while (!ended()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return std::atoi(slurp(code).c_str());
}

TEST_F(CliTest, SigtermWritesBestGainsAndCheckpointThenExitsNonZero) {
  const std::string g = (dir_ / "g.json").string(), ck = (dir_ / "ck.json").string();
  // Stopped once its checkpoint holds evaluations (a state, not a time).
  const int status = TerminateWhen("tune --budget 100000 --ensemble 2 --quiet --out " + g + " --checkpoint " + ck +
                                       " --checkpoint-every 0",
                                   (dir_ / "run").string(), [&](int) { return fs::exists(ck); });
  EXPECT_EQ(status, 143);
  const auto j = nlohmann::json::parse(Slurp(g));
  EXPECT_EQ(j["stop_reason"], "interrupted");
  // Written at once, from what the search has: the start point and the
  // long horizon are not evaluated again, and the gain file says so.
  EXPECT_EQ(j["complete"], false);
  EXPECT_FALSE(j["objective"].contains("start_value"));
  EXPECT_NE(j["findings"].back().get<std::string>().find("the job was stopped"), std::string::npos);
  // Stopped in the search of smc, which asmc starts from: the set written is
  // smc's best so far as asmc, adaptation off, the gain inside its bounds.
  EXPECT_EQ(j["controller_type"], "asmc");
  EXPECT_NE(j["findings"].back().get<std::string>().find("while it tuned smc"), std::string::npos);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(j["gamma"][i], 0.0);
    EXPECT_LT(j["k_min"][i].get<double>(), j["k_init"][i].get<double>());
    EXPECT_LT(j["k_init"][i].get<double>(), j["k_max"][i].get<double>());
  }
  const auto c = nlohmann::json::parse(Slurp(ck));
  EXPECT_EQ(c["jobs"][0].size(), j["evaluations"].get<std::size_t>());
}

// SIGINT while simulate works and writes its log and figures: the process
// ends by the signal (130), and no temporary file (an output before its
// rename, plot data, a figure before its rename) is left. Stopped at four
// states: its program runs, its first progress line, the first entry in
// its folder, the figure folder.
TEST_F(CliTest, InterruptedSimulateLeavesNoTemporaries) {
  int interrupted = 0;
  const std::vector<std::string> moments = {"running", "working", "writing", "figures"};
  for (const std::string& moment : moments) {
    const fs::path out = dir_ / ("run_" + moment);
    fs::create_directories(out);
    const std::string base = (dir_ / moment).string();
    const int status = TerminateWhen(
        "simulate --set simulation.duration=2000 --out " + (out / "run.csv").string() + " --plot " +
            (out / "figs").string(),
        base,
        [&](int pid) {
          if (moment == "running") {
            std::error_code ec;
            return fs::read_symlink("/proc/" + std::to_string(pid) + "/exe", ec) == fs::path(ASMC_BINARY);
          }
          if (moment == "working") return Slurp(base + ".err").find("simulate: ") != std::string::npos;
          if (moment == "writing") return !fs::is_empty(out);
          return fs::exists(out / "figs");
        },
        SIGINT);
    EXPECT_TRUE(status == 130 || status == 0) << moment << ": " << status;
    interrupted += status == 130;
    for (const auto& e : fs::recursive_directory_iterator(out)) {
      const std::string name = e.path().filename().string();
      EXPECT_NE(name[0], '.') << moment << ": left behind: " << e.path();
      EXPECT_EQ(name.find(".tmp"), std::string::npos) << moment << ": left behind: " << e.path();
    }
  }
  EXPECT_GT(interrupted, 0) << "every run ended before its interrupt";
}

// Kill soak: a tune killed with SIGKILL at five moments (each once its
// checkpoint, written after every evaluation here, has grown), each time
// resumed from it, ends with the gains and objective of the run that was
// never interrupted.
TEST_F(CliTest, TuneKilledFiveTimesResumesToTheUninterruptedResult) {
  const std::string run = std::string(ASMC_BINARY) +
                          " tune --set simulation.duration=40 --budget 150 --ensemble 2 --seed 6 --quiet";
  const std::string whole = (dir_ / "whole.json").string(), g = (dir_ / "g.json").string();
  const std::string ck = (dir_ / "ck.json").string();
  ASSERT_EQ(std::system((run + " --out " + whole + " >/dev/null 2>&1").c_str()), 0);
  // Each kill comes once the checkpoint holds 5 to 40 more evaluations than
  // the run resumed from (a state, not a time).
  auto recorded = [&] {
    if (!fs::exists(ck)) return 0;
    try {
      int n = 0;
      const nlohmann::json c = nlohmann::json::parse(Slurp(ck));
      for (const auto& job : c.at("jobs")) n += static_cast<int>(job.size());
      return n;
    } catch (const std::exception&) {
      return 0;
    }
  };
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> more(5, 40);
  int killed = 0;
  for (int k = 0; k < 5; ++k) {
    const int target = recorded() + more(rng);
    const int status = TerminateWhen(
        "tune --set simulation.duration=40 --budget 150 --ensemble 2 --seed 6 --quiet --out " + g + " --checkpoint " +
            ck + " --checkpoint-every 0" + (fs::exists(ck) ? " --resume" : ""),
        (dir_ / "kill").string(), [&](int) { return recorded() >= target; }, SIGKILL);
    killed += status == 137;
    std::cout << "[ kill ] " << k << ": exit " << status << " at " << recorded() << " recorded (target " << target
              << ")\n";
    if (status == 0) break;  // it finished before the kill
  }
  EXPECT_GE(killed, 3) << "the runs ended before their kills: lengthen the run";
  const Result r = Run("tune --set simulation.duration=40 --budget 150 --ensemble 2 --seed 6 --quiet --out " + g +
                       " --checkpoint " + ck + (fs::exists(ck) ? " --resume" : ""));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto a = nlohmann::json::parse(Slurp(whole)), b = nlohmann::json::parse(Slurp(g));
  EXPECT_EQ(b["objective"]["value"], a["objective"]["value"]);
  for (const char* key : {"lambda", "gamma", "epsilon", "k_min", "k_max", "k_init"}) EXPECT_EQ(b[key], a[key]) << key;
  EXPECT_EQ(b["evaluations"], a["evaluations"]);
}

// The held-out objective of a law in a gain file's recommendation.
double value_of_held(const nlohmann::json& rec, const std::string& law) {
  for (const auto& c : rec["candidates"])
    if (c["law"] == law) return c["held_out"]["objective"].get<double>();
  ADD_FAILURE() << "no held-out objective for " << law;
  return 0.0;
}

// --controller auto tunes every candidate law on the same members, each law
// that contains another also from that law's optimum, and writes the one of
// lowest objective with the comparison; a resumed job gives the same file.
TEST_F(CliTest, AutoTunesEveryLawAndWritesTheBestWithTheComparison) {
  const std::string args =
      "tune --controller auto --set simulation.duration=4 --set controller.switching=sat --budget 14 --ensemble 3 "
      "--set simulation.noise.position=0.002 --set ensemble.events.load_time=[1,3] "
      "--set ensemble.events.load_fraction=[0.3,0.5] --seed 4 --quiet --out ";
  const std::string g = (dir_ / "auto.json").string(), ck = (dir_ / "ck.json").string();
  Result r = Run(args + g + " --checkpoint " + ck);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(g));
  const auto& rec = j["recommendation"];
  ASSERT_EQ(rec["candidates"].size(), asmc::tuning::AutoCandidates().size());
  double best = 1e300;
  std::string best_law;
  std::map<std::string, double> value;
  for (const auto& c : rec["candidates"]) value[c["law"]] = c["objective"]["value"].get<double>();
  for (const auto& c : rec["candidates"]) {
    const double v = c["objective"]["value"].get<double>();
    if (v < best) best = v, best_law = c["law"];
    if (c.contains("started_from")) {
      // Started from the contained law's optimum: never worse than it.
      const std::string inner = c["started_from"]["law"];
      EXPECT_EQ(c["started_from"]["value"].get<double>(), value.at(inner)) << c["law"];
      EXPECT_LE(v, value.at(inner)) << c["law"] << " ended worse than " << inner;
    }
  }
  EXPECT_TRUE(rec["candidates"][2].contains("started_from"));  // asmc after smc
  EXPECT_EQ(rec["lowest_on_tuning_members"], best_law);
  // The recommendation: every pair on the 200 held-out members; a law is
  // passed over only for one lower by the 2 % margin with Holm's p < 0.05,
  // and the first law that none beats is written.
  ASSERT_TRUE(rec["held_out"].get<bool>());
  EXPECT_EQ(rec["rule"]["members"], 200);
  EXPECT_EQ(rec["rule"]["margin"], 0.02);
  const std::size_t laws = rec["candidates"].size();
  ASSERT_EQ(rec["comparisons"].size(), laws * (laws - 1) / 2);
  std::set<std::string> beaten;
  for (const auto& c : rec["comparisons"]) {
    const std::string lower = c["lower"], simpler = c["simpler"], other = c["other"];
    const double d = c["difference"].get<double>();
    const double held_s = value_of_held(rec, simpler), held_o = value_of_held(rec, other);
    EXPECT_NEAR(d, (held_s - held_o) / held_s, 1e-12);
    EXPECT_LE(c["interval"][0].get<double>(), c["interval"][1].get<double>());
    EXPECT_GE(c["p_holm"].get<double>(), c["p"].get<double>());
    const double gain = lower == other ? d : -d * held_s / held_o;
    EXPECT_EQ(c["decisive"].get<bool>(), gain >= 0.02 && c["p_holm"].get<double>() < 0.05) << simpler << " " << other;
    if (c["decisive"].get<bool>()) beaten.insert(lower == other ? simpler : other);
  }
  std::string first;
  for (const auto& c : rec["candidates"])
    if (first.empty() && !beaten.count(c["law"].get<std::string>())) first = c["law"];
  EXPECT_EQ(rec["law"], first);
  EXPECT_EQ(j["controller_type"], first);
  EXPECT_EQ(j["objective"]["value"].get<double>(), value.at(first));
  EXPECT_EQ(j["evaluations"], 6 * 14);
  EXPECT_NE(rec["reason"].get<std::string>().find(first + " on 200 held-out members"), std::string::npos);
  // The trace follows the recommended law's search alone.
  const std::string tr = Slurp((dir_ / "auto.trace.csv").string());
  EXPECT_EQ(std::count(tr.begin(), tr.end(), '\n'), 1 + 14);
  // Resumed from its own checkpoint, the job replays to the same file.
  const std::string again = (dir_ / "again.json").string();
  r = Run(args + again + " --checkpoint " + ck + " --resume");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto k = nlohmann::json::parse(Slurp(again));
  EXPECT_EQ(k["recommendation"]["law"], rec["law"]);
  EXPECT_EQ(k["objective"]["value"], j["objective"]["value"]);
  EXPECT_EQ(k["replayed_evaluations"], 6 * 14);
  // Validation scores the other candidates of the comparison beside it.
  const std::string rep = (dir_ / "rep.json").string();
  r = Run("validate --gains " + g + " --baseline " + g + ",candidate=smc --ensemble 3 --seed 9 --quiet --out " + rep);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto v = nlohmann::json::parse(Slurp(rep));
  EXPECT_EQ(v["baselines"][0]["controller"]["controller_type"], "smc");
  EXPECT_EQ(v["baselines"][0]["controller"]["k"], rec["candidates"][0]["gains"]["k"]);
  r = Run("validate --gains " + g + " --baseline " + g + ",candidate=pid --ensemble 3 --seed 9 --quiet --out " + rep);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(",candidate=pid: no law 'pid' in the comparison of " + g + " (it has smc, super-twisting"),
            std::string::npos)
      << r.err;
  // The map: every law on the same members in each cell, the families'
  // ratios from those objectives, and a figure.
  const std::string map = (dir_ / "map.json").string();
  r = Run("adaptation-map --gains " + g + " --events 0,2 --noise 0,1 --ensemble 3 --seed 9 --quiet --out " + map +
          " --plot " + (dir_ / "fig").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto m = nlohmann::json::parse(Slurp(map));
  ASSERT_EQ(m["cells"].size(), 4u);
  for (const auto& cell : m["cells"]) {
    ASSERT_EQ(cell["laws"].size(), asmc::tuning::AutoCandidates().size());
    const auto& l = cell["laws"];
    double asmc_best = 1e300;
    for (const char* a : {"asmc", "asmc-filtered", "asmc-equivalent"})
      asmc_best = std::min(asmc_best, l[a]["objective"].get<double>());
    EXPECT_DOUBLE_EQ(cell["families"]["ASMC"]["ratio"].get<double>(), asmc_best / l["smc"]["objective"].get<double>());
    EXPECT_DOUBLE_EQ(cell["families"]["super-twisting"]["ratio"].get<double>(),
                     l["adaptive-super-twisting"]["objective"].get<double>() /
                         l["super-twisting"]["objective"].get<double>());
  }
  // No noise and no events is not the recorded conditions: the cells differ.
  EXPECT_NE(m["cells"][0]["laws"]["smc"]["objective"], m["cells"][3]["laws"]["smc"]["objective"]);
  EXPECT_TRUE(fs::exists(dir_ / "fig" / "adaptation-map.png"));
  EXPECT_NE(m["reading"].get<std::string>().find("ASMC: adaptation lowers the objective"), std::string::npos);
  r = Run("adaptation-map --gains " + g + " --events 0,1 --noise 1 --ensemble 3 --seed 9 --quiet --retune " +
          (dir_ / "none.yaml").string() + " --out " + map);
  EXPECT_EQ(r.code, 2);
  Write("retune.yaml", "ensemble: {size: 3}\n");
  r = Run("adaptation-map --gains " + g + " --events 1 --noise 1 --ensemble 3 --seed 9 --quiet --retune " +
          (dir_ / "retune.yaml").string() + " --budget 6 --out " + map);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(Slurp(map))["cells"][0]["tuned_here"].get<bool>());
  for (const auto& [flags, message] : std::vector<std::pair<std::string, std::string>>{
           {"--events 0,-1", "--events: must be a comma-separated list of scales in [0, 100] (got '0,-1')"},
           {"--budget 5", "--budget: needs --retune CONFIG"},
           {"--seed 4", "--seed: 4 is the seed"},
           {"--ensemble 2.5", "--ensemble: must be a whole number"}}) {
    const std::string seed = flags.rfind("--seed", 0) == 0 ? "" : " --seed 9";
    r = Run("adaptation-map --gains " + g + " --quiet --out " + map + seed + " " + flags);
    EXPECT_EQ(r.code, 2) << flags;
    EXPECT_NE(r.err.find(message), std::string::npos) << flags << ": " << r.err;
  }
  r = Run("adaptation-map --gains " + again + " --seed 9 --quiet --out " + map);
  EXPECT_EQ(r.code, 0) << r.err;  // a resumed file keeps its comparison
  r = Run("tune --controller auto --pareto tail_rms,torque_rms --out " + (dir_ / "x.json").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--controller auto: cannot be combined with --pareto"), std::string::npos) << r.err;
}

// Nesting: the contained law first, on the same members, then the law asked
// for from its optimum as well, which so ends no higher.
TEST_F(CliTest, NestedTuningNeverEndsAboveTheContainedLaw) {
  for (const char* law : {"asmc-filtered", "adaptive-super-twisting"}) {
    const std::string g = (dir_ / (std::string(law) + ".json")).string();
    const Result r = Run(std::string("tune --controller ") + law +
                         " --nested --set simulation.duration=4 --set controller.switching=sat --budget 12 --ensemble 3 "
                         "--set simulation.noise.position=0.002 --seed 4 --quiet --out " + g);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(Slurp(g));
    EXPECT_EQ(j["controller_type"], law);
    EXPECT_EQ(j["nested"]["law"], std::string(law) == "asmc-filtered" ? "smc" : "super-twisting");
    EXPECT_LE(j["objective"]["value"].get<double>(), j["nested"]["value"].get<double>()) << law;
    EXPECT_EQ(j["evaluations"], 24);
  }
  // On by default; --no-nested, or `nested: false` in the config, searches
  // the law alone (one job) and the gain file says so.
  const std::string shortly = "tune --set simulation.duration=3 --budget 6 --ensemble 2 --quiet --out ";
  const std::string on = (dir_ / "on.json").string(), off = (dir_ / "off.json").string();
  const std::string cfg = Write("alone.yaml", "nested: false\n");
  ASSERT_EQ(Run(shortly + on).code, 0);
  EXPECT_EQ(nlohmann::json::parse(Slurp(on))["tuning"]["nested"], nlohmann::json({"smc", "asmc"}));
  EXPECT_EQ(nlohmann::json::parse(Slurp(on))["evaluations"], 12);
  for (const std::string& alone : {std::string("--no-nested"), "--config " + cfg}) {
    ASSERT_EQ(Run(shortly + off + " " + alone).code, 0) << alone;
    const auto j = nlohmann::json::parse(Slurp(off));
    EXPECT_EQ(j["tuning"]["nested"], false) << alone;
    EXPECT_FALSE(j.contains("nested")) << alone;
    EXPECT_EQ(j["evaluations"], 6) << alone;
  }
  Result r = Run("tune --controller smc --nested --out " + (dir_ / "x.json").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--nested: smc contains no other law"), std::string::npos) << r.err;
  r = Run("tune --nested --no-nested --out " + (dir_ / "x.json").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "x.json"));
}

/// A short field-like tuning config: noise, delay, a limit, drawn periods.
constexpr const char* kFieldConfig = R"(scenario:
  simulation: {duration: 2, noise: {position: 0.001, wheel_speed: 0.01}, delay: true, torque_limit: 150}
  ensemble: {control_period: [0.001, 0.004], m_c: [75.2, 188]}
criteria: {chattering: 1e5, torque_rms: 60}
long_horizon: {duration: 4, members: 2}
search: {budget: 12}
ensemble: {size: 3}
)";

// The conditions a set was tuned under travel with it: validate uses them
// (and says so), prints every override, and sets them aside only when asked.
TEST_F(CliTest, TuningConditionsTravelWithTheGainSet) {
  const std::string cfg = Write("field.yaml", kFieldConfig), g = (dir_ / "g.json").string();
  Result r = Run("tune --config " + cfg + " --seed 3 --quiet --out " + g);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(g));
  const auto& c = j["conditions"];
  EXPECT_EQ(c["format"], "asmc-conditions/1");
  EXPECT_EQ(c["scenario"]["simulation"]["noise"]["position"], 0.001);
  EXPECT_EQ(c["scenario"]["simulation"]["delay"], 1);  // true reads as one sample
  EXPECT_EQ(c["scenario"]["simulation"]["torque_limit"], 150);
  EXPECT_EQ(c["scenario"]["ensemble"]["control_period"], nlohmann::json::array({0.001, 0.004}));
  EXPECT_EQ(c["criteria"]["chattering"], 1e5);
  EXPECT_EQ(c["long_horizon"]["duration"], 4);
  EXPECT_TRUE(j["findings"].is_array());
  EXPECT_TRUE(j["variables"].is_array());

  const std::string rep = (dir_ / "rep.json").string();
  r = Run("validate --gains " + g + " --seed 9 --ensemble 4 --baseline scenario --baseline scenario,switching=sat --out " +
          rep);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("using the conditions " + g + " records"), std::string::npos) << r.err;
  auto v = nlohmann::json::parse(Slurp(rep));
  const std::string cond = v["conditions"];
  EXPECT_NE(cond.find("noise 1 mm"), std::string::npos) << cond;
  EXPECT_NE(cond.find("one-sample delay"), std::string::npos) << cond;
  EXPECT_NE(cond.find("Ts drawn from [1, 4] ms"), std::string::npos) << cond;
  EXPECT_NE(cond.find("horizon 2 s"), std::string::npos) << cond;
  EXPECT_EQ(v["criteria"]["limits"]["chattering"], 1e5);
  EXPECT_EQ(v["baselines"].size(), 2u);
  EXPECT_EQ(v["baselines"][1]["controller"]["switching"], "sat");
  EXPECT_EQ(v["gains"]["long_horizon"]["members"], 4);  // every held-out member
  // The members ran with their own control periods.
  EXPECT_EQ(v["ensemble"]["members"], 4);

  // An override is applied and printed with the recorded value.
  r = Run("validate --gains " + g + " --seed 9 --ensemble 2 --set simulation.control_period=0.01 "
          "--set ensemble.control_period=none --out " + rep);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("override of the recorded conditions: simulation.control_period = 0.01 (recorded 0.001)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(nlohmann::json::parse(Slurp(rep))["conditions"].get<std::string>().find("Ts 10 ms"), std::string::npos);
  // The same scenario named explicitly still gets the recorded conditions;
  // --conditions scenario sets them aside, and says so.
  r = Run("validate --gains " + g + " --scenario paper-infinity --seed 9 --ensemble 2 --out " + rep);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(nlohmann::json::parse(Slurp(rep))["conditions"].get<std::string>().find("noise 1 mm"), std::string::npos);
  r = Run("validate --gains " + g + " --conditions scenario --seed 9 --ensemble 2 --out " + rep);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("set aside"), std::string::npos) << r.err;
  EXPECT_NE(nlohmann::json::parse(Slurp(rep))["conditions"].get<std::string>().find("no noise"), std::string::npos);

  // simulate --gains runs under them too.
  const std::string m = (dir_ / "m.json").string();
  r = Run("simulate --gains " + g + " --metrics " + m);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(m))["metrics"]["duration"], 2.0);

  // A gain file written before conditions were recorded still loads.
  const std::string old = Write("old.json", R"({"lambda": [1, 1], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sat", "width": 0.05,
    "scenario": "paper-infinity", "seed": 1})");
  r = Run(std::string("validate ") + kShort + " --gains " + old + " --seed 9 --ensemble 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("records no tuning conditions"), std::string::npos) << r.err;
}

// stress: a budget in evaluations or time, a checkpoint, a clean stop on
// SIGINT, and a resume that reaches the same worst case.
TEST_F(CliTest, StressHonoursBudgetsCheckpointsAndSignals) {
  const std::string cfg = Write("field.yaml", kFieldConfig), g = (dir_ / "g.json").string();
  ASSERT_EQ(Run("tune --config " + cfg + " --seed 3 --quiet --out " + g).code, 0);
  const std::string out = (dir_ / "s.json").string(), ck = (dir_ / "sck.json").string();
  Result r = Run("stress --gains " + g + " --budget 30 --sampled 6 --quiet --out " + out + " --checkpoint " + ck +
                 " --plot " + (dir_ / "worst").string() + " --markdown " + (dir_ / "s.md").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto a = nlohmann::json::parse(Slurp(out));
  EXPECT_EQ(a["search"]["evaluations"], 30);
  EXPECT_EQ(a["sampled"]["members"], 6);
  EXPECT_GE(a["worst"]["cost"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(dir_ / "worst" / "torques.png"));
  EXPECT_TRUE(fs::exists(dir_ / "s.trace.png"));
  const double m_c = a["worst"]["plant"]["m_c"];
  EXPECT_GE(m_c, 75.2);
  EXPECT_LE(m_c, 188.0);
  // Resumed from its own checkpoint, the same search gives the same worst.
  r = Run("stress --gains " + g + " --budget 30 --sampled 6 --quiet --out " + out + " --checkpoint " + ck +
          " --resume");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto b = nlohmann::json::parse(Slurp(out));
  EXPECT_EQ(b["worst"]["cost"], a["worst"]["cost"]);
  EXPECT_EQ(b["search"]["replayed"], 30);
  // A wall-time budget stops it early.
  r = Run("stress --gains " + g + " --budget 1000000 --max-time 0.5 --sampled 2 --quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_LT(nlohmann::json::parse(Slurp(out))["search"]["evaluations"].get<int>(), 1000000);
  // SIGINT once the checkpoint is written: the worst case so far and the
  // checkpoint are written, exit 130.
  fs::remove(ck);
  const int status = TerminateWhen("stress --gains " + g + " --budget 1000000 --sampled 2 --quiet --out " + out +
                                       " --checkpoint " + ck,
                                   (dir_ / "stop").string(), [&](int) { return fs::exists(ck); }, SIGINT);
  EXPECT_EQ(status, 130);
  EXPECT_EQ(nlohmann::json::parse(Slurp(out))["search"]["stop_reason"], "interrupted");
  EXPECT_FALSE(nlohmann::json::parse(Slurp(ck))["jobs"][0].empty());
}

// Bad inputs of the field-robust jobs: one line, exit 2, nothing written.
TEST_F(CliTest, FieldJobsRefuseBadInputInOneLine) {
  const std::string cfg = Write("field.yaml", kFieldConfig), g = (dir_ / "g.json").string();
  ASSERT_EQ(Run("tune --config " + cfg + " --seed 3 --quiet --out " + g).code, 0);
  const std::string box = Write("nobox.yaml", R"(ensemble: {m_c: [150, 150], I_zzc: [10, 10], I_yy: [0.2, 0.2],
  F_v: [0.5, 0.5], F_s: [1, 1]}
)");
  const std::vector<std::string> inputs = {cfg, g, box};
  const std::string out = (dir_ / "x.json").string();
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"tune --config " + cfg + " --pareto tail_rms,wobble --out " + out, "--pareto: unknown metric 'wobble'"},
      {"tune --config " + cfg + " --pareto tail_rms --out " + out, "--pareto: expected two metrics A,B"},
      {"tune --config " + cfg + " --adversarial 0 --out " + out, "--adversarial: must be a whole number in [1, 100] (got '0')"},
      {"stress --gains " + g + " --conditions scenario --scenario " + box + " --out " + out,
       "no box to search"},
      {"validate --gains " + g + " --scenario paper-circle --seed 9 --out " + out,
       "--scenario: 'paper-circle' conflicts with the conditions"},
      {"stress --gains " + g + " --scenario paper-circle --out " + out,
       "--scenario: 'paper-circle' conflicts with the conditions"},
      {"validate --gains " + g + " --seed 9 --limit wobble=3 --out " + out, "--limit: unknown metric 'wobble'"},
      {"validate --gains " + g + " --seed 9 --limit chattering=-1 --out " + out, "the limit must be a number > 0"},
      {"validate --gains " + g + " --seed 9 --conditions maybe --out " + out, "--conditions: must be recorded or scenario"},
      {"stress --gains " + g + " --target worst --out " + out, "--target: must be one of objective, margin"},
      {"validate --gains " + g + " --seed 9 --baseline scenario,switching=wiggle --out " + out,
       "must be one of sign, sat, tanh"},
  };
  for (const Case& c : cases) {
    const Result r = Run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // The gain file and trace of the good run are the only outputs.
  for (const std::string& f : Outputs(inputs))
    EXPECT_TRUE(f.find("g.trace") != std::string::npos) << f;
}

class CliTuneBadInputTest : public CliTest, public ::testing::WithParamInterface<BadInput> {};

TEST_P(CliTuneBadInputTest, OneLineNonZeroExitNothingWritten) {
  const BadInput& c = GetParam();
  std::vector<std::string> inputs;
  std::string args = std::string("tune ") + kShort + " --out " + (dir_ / "g.json").string() +
                     " --checkpoint " + (dir_ / "ck.json").string();
  if (c.yaml) {
    const std::string path = Write("tune.yaml", c.yaml);
    inputs.push_back(path);
    args += " --config " + path;
  }
  args += std::string(" ") + c.args;
  const Result r = Run(args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
  EXPECT_TRUE(Outputs(inputs).empty()) << Outputs(inputs).front();
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, CliTuneBadInputTest,
    ::testing::Values(
        BadInput{"LowerAboveUpper", "variables:\n  lambda: [3, 1]\n", "",
                 "tune.yaml: variables.lambda1: lower bound 3 is above upper bound 1"},
        BadInput{
            "UnknownAlgorithm", nullptr, "--algorithm GN_FOO",
            "--algorithm: 'GN_FOO' is not an algorithm; valid: default, RANDOM, GN_DIRECT"},
        BadInput{"GradientAlgorithm", nullptr, "--algorithm LD_LBFGS", "needs gradients"},
        BadInput{"ZeroBudget", nullptr, "--budget 0", "--budget: must be a whole number in [1, 100000000] (got '0')"},
        BadInput{"ZeroEnsemble", nullptr, "--ensemble 0", "--ensemble: must be a whole number in [1, 10000000] (got '0')"},
        BadInput{"BadObjective", nullptr, "--objective cvar:2",
                 "--objective: 'cvar:2': the cvar level must be in [0, 1)"},
        BadInput{"UnknownObjective", nullptr, "--objective median",
                 "--objective: unknown aggregate 'median'"},
        BadInput{"UnknownConfigKey", "search:\n  budjet: 5\n", "",
                 "unknown key 'search.budjet'; did you mean 'search.budget'?"},
        BadInput{"MissingCheckpoint", nullptr, "--resume", "ck.json: cannot read checkpoint"},
        BadInput{"BadScenarioForTune", nullptr, "--set plant.m_c=0",
                 "--set: plant.m_c: must be a finite number >= 0.001"},
        BadInput{"BadSwitchingInConfig", "switching: signum\n", "",
                 "tune.yaml: switching: must be one of sign, sat, tanh (got 'signum')"},
        BadInput{"UnknownLaw", "controller_type: pid\n", "",
                 "tune.yaml: controller_type: must be one of asmc, asmc-projected, "}),
    [](const ::testing::TestParamInfo<BadInput>& p) { return std::string(p.param.name); });
#endif

#ifdef ASMC_WITH_IDENTIFICATION
// From a recorded log to an identified plant, and that plant back into
// simulation and validation.
// identify runs in a module that asmc loads only for it: a binary without
// the module beside it runs every other command, loads no Ceres library at
// start, and says in one line what identify misses.
TEST_F(CliTest, IdentifyIsAModuleTheOtherCommandsDoNotLoad) {
  const Result libs = RunShell(std::string("ldd ") + ASMC_BINARY);
  ASSERT_EQ(libs.code, 0);
  for (const char* lib : {"libceres", "libglog", "libgflags", "libcholmod", "liblapack", "libgfortran"})
    EXPECT_EQ(libs.out.find(lib), std::string::npos) << lib << " is loaded at start:\n" << libs.out;
  EXPECT_EQ(libs.out.find("libmpi"), std::string::npos);

  const fs::path alone = dir_ / "alone";
  fs::create_directories(alone / "bin");
  fs::copy_file(ASMC_BINARY, alone / "bin" / "asmc");
  fs::permissions(alone / "bin" / "asmc", fs::perms::owner_all);
  const std::string exe = (alone / "bin" / "asmc").string();
  const std::string metrics = (dir_ / "m.json").string();
  Result r = RunShell(exe + " simulate --quiet --set simulation.duration=1 --metrics " + metrics);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(metrics));
  const std::string log = Write("log.csv", "t,omega1,omega2,tau1,tau2\n0,0,0,1,1\n0.01,0.1,0.1,1,1\n");
  const std::string params = (dir_ / "params.json").string();
  r = RunShell(exe + " identify " + log + " --out " + params);
  EXPECT_EQ(r.code, 69) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("identify needs libasmc_identify.so beside asmc"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(params));
}

TEST_F(CliTest, RecordIdentifyThenSimulateAndValidateOnTheEstimate) {
  const std::string log = (dir_ / "log.csv").string(), params = (dir_ / "params.json").string();
  Result r =
      Run("simulate --record-log " + log +
          " --set record.duration=20 --set record.sample_rate=200 "
          "--set record.speed_noise=0.01 --set record.encoder_counts=2048 --set plant.F_v=[0.4,0.6] --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(log);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,theta1,theta2,omega1,omega2,tau1,tau2,x,y,phi");
  r = Run("identify " + log + " --out " + params + " --plot " + (dir_ / "figs").string() + " --holdout 0.25");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(params));
  EXPECT_EQ(j["format"], "asmc-params/1");
  EXPECT_FALSE(j["identifiability"]["rank_deficient"].get<bool>());
  EXPECT_TRUE(j["covariance"].is_object());
  EXPECT_NEAR(j["parameters"]["F_v2"]["value"].get<double>(), 0.6, 0.05);
  EXPECT_TRUE(j["parameters"]["F_v2"].contains("ci95"));
  EXPECT_GT(j["validation"]["logs"][0]["free_run"]["fit_percent"][0].get<double>(), 90.0);
  EXPECT_TRUE(fs::exists(dir_ / "figs" / "fit-validation-1.png"));
  // k-step prediction on the held-out quarter, pooled and per log, beside
  // persistence; the model identified from the log beats holding the speed.
  const auto& pred = j["prediction"];
  EXPECT_EQ(pred["data"], "held-out");
  ASSERT_EQ(pred["pooled"].size(), 3u);
  EXPECT_EQ(pred["pooled"][2]["samples"], 300);  // 1.5 s at 200 Hz
  EXPECT_NEAR(pred["pooled"][2]["seconds"].get<double>(), 1.5, 1e-9);
  EXPECT_GT(pred["pooled"][2]["fit_percent"].get<double>(), pred["pooled"][2]["persistence_fit_percent"].get<double>());
  EXPECT_EQ(pred["logs"].size(), 1u);
  // Output error from the equation-error estimate and 4 space-filling starts.
  EXPECT_EQ(j["fit"]["minima"]["starts"], 5);
  EXPECT_GE(j["fit"]["minima"]["distinct"].get<int>(), 1);
  EXPECT_NE(r.out.find("output-error minima: 5 start(s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("k-step-ahead prediction on held-out data"), std::string::npos) << r.out;

  const std::string m = (dir_ / "m.json").string();
  r = Run("simulate --plant " + params + " --set simulation.duration=5 --metrics " + m);
  ASSERT_EQ(r.code, 0) << r.err;
  // A key the file does not know is refused with the nearest one.
  auto edited = nlohmann::json::parse(Slurp(params));
  edited["parametres"] = 1;
  const std::string typo = Write("typo.params.json", edited.dump());
  r = Run("simulate --plant " + typo);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown key 'parametres'; did you mean 'parameters'?"), std::string::npos) << r.err;
  const std::string rep = (dir_ / "rep.json").string();
  r = Run("validate --plant " + params + " --set simulation.duration=3 --gains " +
          Write("g.json", R"({"lambda": [1, 1],
      "gamma": [3, 4], "epsilon": [0.02, 0.02], "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20],
      "switching": "sat", "width": 0.05})") +
          " --seed 5 --ensemble 4 --out " + rep);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto v = nlohmann::json::parse(Slurp(rep));
  EXPECT_NE(v["ensemble"]["distribution"].get<std::string>().find("gaussian"), std::string::npos);
}

// tune --plant builds the problem around the identified robot: the
// controller's model is the estimate, the torque limit the robot's, and the
// reference is slowed until the robot can follow it; validate then reads
// all of it from the gain file.
TEST_F(CliTest, TuneForAnIdentifiedRobotFitsTheProblemToItsLimits) {
  const std::string robot = R"({"format": "asmc-params/1", "geometry": {"r": 0.13, "b": 0.28},
    "coulomb_width": 0.0, "parametrisation": "base",
    "limits": {"torque": {"value": 15, "unit": "N m"}, "speed": {"value": 2, "unit": "rad/s"}},
    "parameters": {"H_sum": {"value": 2.0}, "H_diff": {"value": 2.3}, "F_v1": {"value": 0.5},
                   "F_v2": {"value": 0.5}, "F_s1": {"value": FS1}, "F_s2": {"value": 3.0}},
    "covariance": {"names": ["H_sum", "F_s1"], "matrix": [[0.01, 0], [0, 0.04]]}})";
  auto with_fs1 = [&](const std::string& name, const std::string& fs1) {
    std::string text = robot;
    text.replace(text.find("FS1"), 3, fs1);
    return Write(name, text);
  };
  const std::string params = with_fs1("robot.json", "3.0"), gains = (dir_ / "g.json").string();
  const std::string quick = " --budget 6 --ensemble 4 --set simulation.control_period=0.004";
  Result r = Run("tune --plant " + params + quick + " --out " + gains);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("the controller's model is the estimate in " + params), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the reference is fitted to the robot in " + params), std::string::npos) << r.err;
  const auto sc = nlohmann::json::parse(Slurp(gains))["conditions"]["scenario"];
  EXPECT_EQ(sc["simulation"]["torque_limit"].get<double>(), 15.0);
  // At the paper's pace the infinity asks about 3.5 rad/s of these wheels:
  // the period grows until it asks 1 (half the limit), the run with it.
  const double period = sc["trajectory"]["period"].get<double>();
  EXPECT_GT(period, 60.0);
  EXPECT_LT(period, 200.0);
  EXPECT_DOUBLE_EQ(sc["simulation"]["duration"].get<double>(), period);
  EXPECT_DOUBLE_EQ(sc["nominal"]["h11"].get<double>(), 2.15);
  EXPECT_DOUBLE_EQ(sc["nominal"]["F_s"][0].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(sc["nominal"]["d"].get<double>(), 0.5);  // the scenario's look-ahead point
  r = Run("validate --gains " + gains + " --ensemble 3 --seed 9 --out " + (dir_ / "v.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("torque limit 15 N m"), std::string::npos) << r.out;
  // A waypoint path from the tuning config is slowed the same way: every
  // time by the factor of the run's duration.
  const std::string wp = Write("wp.yaml", "scenario:\n  trajectory:\n    type: waypoints\n"
                                          "    waypoints: [[0, 0.5, 0], [10, 2.5, 1], [20, 4.5, 0]]\n"
                                          "  simulation: {duration: 25}\n");
  r = Run("tune --plant " + params + quick + " --config " + wp + " --out " + (dir_ / "gw.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto sw = nlohmann::json::parse(Slurp((dir_ / "gw.json").string()))["conditions"]["scenario"];
  const double k = sw["simulation"]["duration"].get<double>() / 25.0;
  EXPECT_GT(k, 1.0);
  EXPECT_NEAR(sw["trajectory"]["waypoints"][2][0].get<double>(), 20.0 * k, 1e-9 * k);
  EXPECT_EQ(sw["trajectory"]["waypoints"][2][1].get<double>(), 4.5);
  // A period of the user's own is kept.
  r = Run("tune --plant " + params + quick + " --set trajectory.period=40 --out " + (dir_ / "g40.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp((dir_ / "g40.json").string()))["conditions"]["scenario"]["trajectory"]
                ["period"].get<double>(), 40.0);
  // Friction that takes all of the torque limit: refused, naming the file and the wheel.
  const std::string stuck = with_fs1("stuck.json", "15.5");
  r = Run("tune --plant " + stuck + quick + " --out " + (dir_ / "g2.json").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(stuck + ": the identified robot cannot follow scenario 'paper-infinity' within its limits: "
                               "wheel 1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "g2.json"));
#ifdef ASMC_WITH_IDENTIFICATION
  // excite takes the robot's limits from the file too: its input, recorded
  // on the estimate, stays within 15 N m and 2 rad/s.
  const std::string ex = (dir_ / "ex.csv").string(), sc_out = (dir_ / "ex.json").string(),
                    log = (dir_ / "ex-log.csv").string();
  r = Run("excite --plant " + params + " --duration 20 --rate 50 --out " + ex + " --scenario-out " + sc_out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("within 15 N m"), std::string::npos) << r.out;
  ASSERT_EQ(Run("simulate --scenario " + sc_out + " --record-log " + log + " -q").code, 0);
  std::istringstream rows(Slurp(log));
  std::string line;
  std::getline(rows, line);  // t,theta1,theta2,omega1,omega2,tau1,tau2,...
  double speed = 0.0, torque = 0.0;
  for (; std::getline(rows, line);) {
    double v[7];
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                          &v[6]), 7) << line;
    speed = std::max({speed, std::abs(v[3]), std::abs(v[4])});
    torque = std::max({torque, std::abs(v[5]), std::abs(v[6])});
  }
  EXPECT_LE(speed, 2.0 + 1e-9);
  EXPECT_GT(speed, 1.0);  // the input uses the room it has
  EXPECT_LE(torque, 15.0 + 1e-9);
#endif
}

TEST_F(CliTest, IdentifyConfigFixesBoundsAndPriors) {
  const std::string log = (dir_ / "log.csv").string(), params = (dir_ / "params.json").string();
  ASSERT_EQ(Run("simulate --record-log " + log + " --set record.duration=10 --set record.sample_rate=200 --quiet").code, 0);
  const std::string config = Write("id.yaml", R"(method: ee
parameters:
  F_v1: {value: 0.5, fixed: true}
  F_s2: {min: 0.2, max: 3.0}
  H_sum: {prior: [1.27, 0.01]}
)");
  Result r = Run("identify " + log + " --config " + config + " --holdout 0 --out " + params);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(params));
  EXPECT_FALSE(j["parameters"]["F_v1"]["free"].get<bool>());
  EXPECT_EQ(j["parameters"]["F_v1"]["value"].get<double>(), 0.5);
  EXPECT_TRUE(j["parameters"]["F_s2"]["free"].get<bool>());
  EXPECT_EQ(j["parameters"]["H_sum"]["prior"][1].get<double>(), 0.01);
  EXPECT_EQ(j["method"], "equation-error");
  // The robot's limits for tune --plant: the largest |tau| and |omega| the
  // training log shows, the smaller wheel's; or the config's.
  {
    std::ifstream in(log);
    std::string line;
    std::getline(in, line);  // t,theta1,theta2,omega1,omega2,tau1,tau2,...
    double peak[2][2] = {};
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::stringstream row(line);
      for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
      for (int i = 0; i < 2; ++i) {
        peak[0][i] = std::max(peak[0][i], std::abs(v[5 + i]));
        peak[1][i] = std::max(peak[1][i], std::abs(v[3 + i]));
      }
    }
    EXPECT_DOUBLE_EQ(j["limits"]["torque"]["value"].get<double>(), std::min(peak[0][0], peak[0][1]));
    EXPECT_DOUBLE_EQ(j["limits"]["speed"]["value"].get<double>(), std::min(peak[1][0], peak[1][1]));
    const std::string limited = Write("limited.yaml", "torque_limit: 42\nspeed_limit: 7\n");
    ASSERT_EQ(Run("identify " + log + " --config " + limited + " --holdout 0 --quiet --out " + params).code, 0);
    const auto l = nlohmann::json::parse(Slurp(params))["limits"];
    EXPECT_EQ(l["torque"]["value"].get<double>(), 42.0);
    EXPECT_EQ(l["speed"]["value"].get<double>(), 7.0);
    EXPECT_EQ(l["speed"]["from"], "the identification config");
  }
  // The command line says the same thing with flags, and wins over the config.
  r = Run("identify " + log + " --config " + config + " --free F_v1 --fix F_s1=1.0 --holdout 0 --out " + params);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto k = nlohmann::json::parse(Slurp(params));
  EXPECT_TRUE(k["parameters"]["F_v1"]["free"].get<bool>());
  EXPECT_FALSE(k["parameters"]["F_s1"]["free"].get<bool>());
  // The method a params.json records is a name --method takes.
  ASSERT_EQ(Run("identify " + log + " --holdout 0 --quiet --out " + params).code, 0);
  const std::string method = nlohmann::json::parse(Slurp(params))["method"];
  EXPECT_EQ(method, "equation-error+output-error");
  r = Run("identify " + log + " --method " + method + " --holdout 0 --quiet --out " + params);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(params))["method"], method);
  r = Run("identify " + log + " --prior F_vv=1:2 --out " + params);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'F_vv' is not a parameter; did you mean 'F_v1'?"), std::string::npos) << r.err;
}

// --validate-on takes one list per use and leaves the training logs alone,
// wherever it stands; --restart-every is the validation's own horizon,
// apart from the shooting segment.
TEST_F(CliTest, IdentifyValidateOnTakesOnlyItsListAndRestartIsItsOwnKnob) {
  const std::string a = (dir_ / "a.csv").string(), b = (dir_ / "b.csv").string(), c = (dir_ / "c.csv").string();
  for (const auto& [log, seed] : {std::pair{a, 1}, std::pair{b, 2}, std::pair{c, 3}})
    ASSERT_EQ(Run("simulate --record-log " + log + " --set record.duration=6 --set record.sample_rate=100 --set " +
                  "record.seed=" + std::to_string(seed) + " --quiet")
                  .code,
              0);
  const std::string params = (dir_ / "p.json").string();
  Result r = Run("identify --validate-on " + b + "," + c + " " + a + " --method ee --restart-every 0.5 --out " +
                 params);
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(Slurp(params));
  ASSERT_EQ(j["data"]["fit"].size(), 1u);
  EXPECT_EQ(j["data"]["fit"][0]["log"], a);
  ASSERT_EQ(j["validation"]["logs"].size(), 2u);
  EXPECT_EQ(j["validation"]["logs"][0]["log"], b);
  EXPECT_EQ(j["validation"]["logs"][1]["log"], c);
  EXPECT_EQ(j["validation"]["logs"][0]["horizon_s"], 0.5);
  EXPECT_EQ(j["fit"]["segment_length_s"], 2.0);
  EXPECT_NE(r.out.find("restarted every 0.5 s"), std::string::npos) << r.out;
  // Equation error alone: no claim about a second method on the time line.
  EXPECT_EQ(r.out.find("(after equation error"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("checked excitation"), std::string::npos) << r.out;
  // Output error alone says what equation error did for it.
  r = Run("identify " + a + " --method oe --starts 0 --holdout 0 --out " + params);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("(started from the given values; equation error checked excitation"), std::string::npos)
      << r.out;
  // Used twice, it adds; the prediction is scored on both held-out files.
  r = Run("identify --validate-on " + b + " --validate-on " + c + " " + a + " --method ee --out " + params);
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(Slurp(params));
  EXPECT_EQ(j["validation"]["logs"].size(), 2u);
  EXPECT_EQ(j["prediction"]["logs"].size(), 2u);
  // One training log of 600 samples, too short for blocks: no spread, and
  // the report says the intervals are local; every free parameter says
  // whether it is determined.
  EXPECT_NE(r.out.find("one training log too short to cut into blocks; the intervals are local"), std::string::npos)
      << r.out;
  EXPECT_EQ(j["parameters"]["F_v1"]["interval_from"], "local standard error");
  EXPECT_TRUE(j["parameters"]["F_v1"]["determined"].is_boolean());
  EXPECT_EQ(j["parameters"]["F_v1"]["prediction_sensitivity"]["scales"][1], 3.0);
  // Two training logs: one refit leaves out each.
  r = Run("identify " + a + " " + b + " --validate-on " + c + " --method ee --out " + params);
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(Slurp(params));
  EXPECT_EQ(j["parameters"]["F_v1"]["leave_one_log_out"]["folds"], 2);
  EXPECT_EQ(j["parameters"]["F_v1"]["leave_one_log_out"]["estimates"].size(), 2u);
  EXPECT_NE(r.out.find("spread: 2 leave-one-log-out refits"), std::string::npos) << r.out;
}

#ifdef ASMC_WITH_TUNING  // the table covers tune, validate and stress too
// Bad input on every subcommand and flag, table-driven: exit 2, one line
// that starts "asmc: error: " and names the flag, key or file, and no file
// written. {dir} is the test's folder, {gains} a valid gain file in it,
// {log} a valid wheel log; {dir}/big.json a gain file with 1e400 in it.
struct CommandCase {
  const char* name;
  const char* args;
  const char* expect;
};

void PrintTo(const CommandCase& c, std::ostream* os) { *os << c.name; }

class CliEveryCommandBadInputTest : public CliTest, public ::testing::WithParamInterface<CommandCase> {};

TEST_P(CliEveryCommandBadInputTest, OneLineNamingTheFlagNothingWritten) {
  const CommandCase& c = GetParam();
  const std::string gains = Write("good.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "tanh", "width": 0.05})");
  std::string log = "t,omega1,omega2,tau1,tau2\n";
  for (int k = 0; k < 400; ++k) {
    const double t = 0.01 * k;
    log += std::to_string(t) + "," + std::to_string(std::sin(t)) + "," + std::to_string(std::cos(1.3 * t)) + "," +
           std::to_string(std::sin(2.1 * t)) + "," + std::to_string(std::cos(0.7 * t)) + "\n";
  }
  const std::string log_path = Write("log.csv", log);
  const std::string big = Write("big.json", R"({"lambda": [1e400, 1], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "tanh", "width": 0.05})");
  // Inputs an output may be pointed at: a scenario, configs, a second log, a
  // symlink, a hard link, a '..' path, the names of implied outputs (the
  // trace and its figure beside --out) and a file inside a plot folder.
  const std::string scen = Write("scen.yaml", "simulation: {duration: 2}\n");
  const std::string conf = Write("conf.yaml", "search: {budget: 3}\n");
  std::vector<std::string> inputs = {gains, log_path, big, scen, conf};
  for (const char* copy : {"base.json", "ident.yaml", "log2.csv", "g.trace.csv", "g2.trace.png", "s.trace.csv",
                           "f.front.csv", "f.front.png"})
    inputs.push_back(Write(copy, std::string(copy).find(".csv") != std::string::npos ? log : Slurp(gains)));
  fs::create_symlink(scen, dir_ / "link.yaml");
  fs::create_symlink(gains, dir_ / "link.json");
  fs::create_symlink(log_path, dir_ / "link.csv");
  fs::create_hard_link(scen, dir_ / "hard.yaml");
  fs::create_hard_link(gains, dir_ / "hard.json");
  fs::create_directories(dir_ / "figs");
  for (const char* extra : {"link.yaml", "link.json", "link.csv", "hard.yaml", "hard.json", "figs"})
    inputs.push_back((dir_ / extra).string());
  inputs.push_back(Write("figs/errors.png", Slurp(scen)));
  // Documents that are no document: empty, comments only, two of them; a
  // config asking for a recommendation no statistician would sign; a FIFO
  // nobody reads.
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"empty.yaml", ""},
           {"comments.yaml", "# only a comment\n\n"},
           {"two.yaml", "simulation: {duration: 2}\n---\nsimulation: {duration: 3}\n"},
           {"rec-few.yaml", "recommendation: {members: 5}\n"},
           {"rec-level.yaml", "recommendation: {level: 0.9}\n"},
           {"rec-margin.yaml", "recommendation: {margin: -0.1}\n"},
           {"rec-resamples.yaml", "recommendation: {resamples: 1.5}\n"}})
    inputs.push_back(Write(name, text));
  const std::string fifo = (dir_ / "fifo").string();
  EXPECT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  inputs.push_back(fifo);
  std::vector<std::pair<std::string, std::string>> before;
  for (const std::string& in : inputs)
    if (fs::is_regular_file(in)) before.emplace_back(in, Slurp(in));
  auto expand = [&](std::string s) {
    for (const auto& [key, value] :
         {std::pair<std::string, std::string>{"{dir}", dir_.string()}, {"{gains}", gains}, {"{log}", log_path},
          {"{scen}", scen}, {"{conf}", conf}})
      for (std::size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size()))
        s.replace(at, key.size(), value);
    return s;
  };
  const Result r = Run(expand(c.args), true);
  EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("asmc: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
  const std::vector<std::string> left = Outputs(inputs);
  EXPECT_TRUE(left.empty()) << c.args << " left " << left.front();
  // Every input is as it was, byte for byte, and the links still are links.
  for (const auto& [path, text] : before) EXPECT_EQ(Slurp(path), text) << c.args << " changed " << path;
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.yaml")) << c.args;
  EXPECT_EQ(fs::hard_link_count(scen), 2u) << c.args;
}

// An output respects what stands at its path: a symbolic link keeps being
// a link and its target is written (with its mode), a file's mode stays, a
// device node stays a device and gets the bytes, /dev/stdout writes into
// the process's stdout, a FIFO that someone reads gets the document.
TEST_F(CliTest, OutputsRespectWhatTheyReplace) {
  const std::string real = Write("real.json", "{}"), link = (dir_ / "link.json").string();
  fs::create_symlink("real.json", link);
  ASSERT_EQ(::chmod(real.c_str(), 0600), 0);
  Result r = Run("simulate --set simulation.duration=1 --quiet --metrics " + link);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_NE(Slurp(real).find("\"metrics\""), std::string::npos);
  struct stat st {};
  ASSERT_EQ(::stat(real.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  // A link to a file that is not there yet: the file is made, the link stays.
  const std::string dangling = (dir_ / "dangling.json").string();
  fs::create_symlink("made.json", dangling);
  r = Run("simulate --set simulation.duration=1 --quiet --metrics " + dangling);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dangling));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "made.json"));
  // /dev/stdout: the document comes on stdout, and the file the shell
  // opened for it is still the one the shell writes.
  r = Run("simulate --set simulation.duration=1 --quiet --metrics /dev/stdout");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"metrics\""), std::string::npos) << r.out;
  // A FIFO with a reader gets the bytes and stays a FIFO.
  const std::string fifo = (dir_ / "pipe").string(), got = (dir_ / "got.json").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  r = RunShell("cat " + fifo + " > " + got + " & " + ASMC_BINARY +
               " simulate --set simulation.duration=1 --quiet --metrics " + fifo + "; wait");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(Slurp(got).find("\"metrics\""), std::string::npos);
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  // A device node (root only): it stays a device and reads as before.
  const std::string null = (dir_ / "null").string();
  if (::geteuid() != 0 || ::mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) GTEST_SKIP() << "not root";
  r = Run("simulate --set simulation.duration=1 --quiet --metrics " + null + " --out " + null + ".csv");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(::stat(null.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_EQ(Slurp(null), "");
}

// A tmpfs of `size` ("48k") mounted at `path` while alive; root only
// (mounted() is false elsewhere, and the test skips).
class ScratchTmpfs {
 public:
  ScratchTmpfs(const fs::path& path, const std::string& size) : path_(path.string()) {
    fs::create_directories(path);
    mounted_ = ::geteuid() == 0 &&
               std::system(("mount -t tmpfs -o size=" + size + " tmpfs " + path_ + " 2>/dev/null").c_str()) == 0;
  }
  ~ScratchTmpfs() {
    if (mounted_) (void)std::system(("umount " + path_).c_str());
  }
  ScratchTmpfs(const ScratchTmpfs&) = delete;
  ScratchTmpfs& operator=(const ScratchTmpfs&) = delete;
  bool mounted() const { return mounted_; }

 private:
  std::string path_;
  bool mounted_ = false;
};

// A full file system (a 48 KiB tmpfs, root only): every write that ran out
// of space is exit 2 naming the file and the reason; nothing is reported as
// written, and nothing the run made is left, plot data and folders included.
TEST_F(CliTest, AFullFileSystemIsAnErrorAndLeavesNothing) {
  const fs::path full = dir_ / "full";
  const ScratchTmpfs tmpfs(full, "48k");
  if (!tmpfs.mounted()) GTEST_SKIP() << "needs root to mount a tmpfs";
  auto entries = [&] {
    std::vector<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(full)) names.push_back(e.path().filename().string());
    return names;
  };
  // Room for the gain file but not its trace figure.
  Result r = Run("tune --set simulation.duration=3 --budget 10 --ensemble 2 --seed 1 --out " + (full / "g.json").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("cannot write output"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("wrote"), std::string::npos) << r.err;
  EXPECT_TRUE(entries().empty()) << entries().front();
  r = Run("simulate --set simulation.duration=3 --quiet --plot " + (full / "run").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(entries().empty()) << entries().front();
  // Then full to the last block: a small JSON fails too, by name.
  (void)std::system(("dd if=/dev/zero of=" + (full / "fill").string() + " bs=1k count=100 2>/dev/null").c_str());
  r = Run("simulate --set simulation.duration=2 --quiet --metrics " + (full / "m.json").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find((full / "m.json").string() + ": cannot write output (No space left on device)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(entries(), std::vector<std::string>{"fill"});
}

// Every command that writes files, as the stop and full-disk tests run it:
// its arguments with {out} for the folder its outputs go to, and the files
// a stopped run keeps on purpose (tune and stress write their best so far).
struct OutputCommand {
  std::string name, args;
  std::set<std::string> kept_on_stop;
};

std::vector<OutputCommand> OutputCommands(const std::string& gains, const std::string& auto_gains,
                                          const std::string& log) {
  std::vector<OutputCommand> c = {
      {"simulate", "simulate --set simulation.duration=300 --out {out}/run.csv --plot {out}/figs --metrics {out}/m.json", {}},
      {"reproduce", "reproduce --out {out}/paper", {}},
      {"tune",
       "tune --set simulation.duration=3 --budget 400 --ensemble 4 --seed 2 --out {out}/g.json",
       {"g.json", "g.trace.csv", "g.trace.png"}},
      {"validate", "validate --gains " + gains + " --seed 3 --ensemble 300 --out {out}/v.json --markdown {out}/v.md", {}},
      {"stress",
       "stress --gains " + gains + " --budget 3000 --out {out}/s.json --markdown {out}/s.md --plot {out}/worst",
       {"s.json", "s.md", "s.trace.csv", "s.trace.png", "worst", "errors.png", "gains.png", "sliding.png", "torques.png",
        "trajectory.png"}},
      {"identify", "identify " + log + " --out {out}/p.json --plot {out}/figs", {}},
      {"excite", "excite --duration 600 --torque-limit 50 --out {out}/e.csv", {}},
      {"export", "export --gains " + gains + " --out {out}/exp", {}},
      {"adaptation-map",
       "adaptation-map --gains " + auto_gains + " --ensemble 4 --events 0,1 --noise 0,1 --seed 5 --out {out}/map.json --plot {out}/map", {}},
      {"report", "report --gains " + auto_gains + " --out {out}/r.html", {}},
      {"hil", "hil --gains " + gains + " --duration 3 --out {out}/h.json", {}}};
  if (std::system("command -v arm-none-eabi-gcc >/dev/null && command -v qemu-system-arm >/dev/null") == 0)
    c.push_back({"pil", "pil --gains " + gains + " --replay-duration 1 --out {out}/pil.json", {}});
  return c;
}

std::string WithOut(std::string args, const std::string& out) {
  for (std::size_t at = args.find("{out}"); at != std::string::npos; at = args.find("{out}", at + out.size()))
    args.replace(at, 5, out);
  return args;
}

// The inputs the output commands read: a fixed gain set, a gain file of a
// law comparison (for adaptation-map) and a recorded log (for identify).
struct OutputInputs {
  std::string gains, auto_gains, log;
};

class CliOutputTest : public CliTest {
 protected:
  OutputInputs MakeInputs() {
    OutputInputs in;
    in.gains = Write("g.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sat", "width": 0.05})");
    in.auto_gains = (dir_ / "auto.json").string();
    in.log = (dir_ / "log.csv").string();
    const std::string rec = Write("rec.yaml", "recommendation: {members: 10}\n");
    EXPECT_EQ(Run("tune --controller auto --set simulation.duration=3 --budget 6 --ensemble 2 --config " + rec +
                  " --quiet --out " + in.auto_gains).code, 0);
    EXPECT_EQ(Run("simulate --set simulation.duration=10 --quiet --record-log " + in.log).code, 0);
    return in;
  }
};


// A long run's figure draws its envelope: a run of up to kPlotRowsWhole rows
// whole; a longer one in kPlotBuckets buckets, each keeping its ends and the
// rows of every column's minimum and maximum, in time order, so a band of
// chattering keeps its extremes.
TEST(PlotRowsTest, ALongRunKeepsEveryBucketsExtremesInOrder) {
  const std::size_t short_run = asmc::app::kPlotRowsWhole;
  const auto flat = [](std::size_t, std::size_t) { return 0.0; };
  EXPECT_EQ(asmc::app::PlotRows(short_run, 3, flat).size(), short_run);
  const std::size_t n = 300001;
  // Column 0 chatters between -1 and 1 with a spike of 5 at row 123457;
  // column 1 is a ramp.
  const auto value = [](std::size_t k, std::size_t j) {
    if (j == 1) return static_cast<double>(k);
    return k == 123457 ? 5.0 : (k % 2 == 0 ? 1.0 : -1.0);
  };
  const std::vector<std::size_t> rows = asmc::app::PlotRows(n, 2, value);
  EXPECT_LT(rows.size(), 6u * asmc::app::kPlotBuckets);
  EXPECT_TRUE(std::is_sorted(rows.begin(), rows.end()));
  EXPECT_EQ(std::adjacent_find(rows.begin(), rows.end()), rows.end()) << "a row twice";
  EXPECT_EQ(rows.front(), 0u);
  EXPECT_EQ(rows.back(), n - 1);
  EXPECT_NE(std::find(rows.begin(), rows.end(), std::size_t{123457}), rows.end()) << "the spike is lost";
  // Every bucket holds both extremes of the chattering column.
  const std::size_t size = (n + asmc::app::kPlotBuckets - 1) / asmc::app::kPlotBuckets;
  for (std::size_t from = 0; from < n; from += size) {
    bool low = false, high = false;
    for (std::size_t k : rows)
      if (k >= from && k < from + size) low |= value(k, 0) == -1.0, high |= value(k, 0) >= 1.0;
    EXPECT_TRUE(low && high) << "bucket at row " << from;
  }
}

// A job's size is estimated before it starts: one whose runs cannot be held
// is refused (a battery row), one of more than ten minutes says how long
// before its work begins.
TEST_F(CliTest, ALongJobSaysHowLongBeforeItsWork) {
  const std::string g = Write("g.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sat", "width": 0.05})");
  const std::string base = (dir_ / "long").string();
  const int status = TerminateWhen("validate --gains " + g + " --seed 3 --ensemble 1000 --set simulation.duration=100000",
                                   base, [&](int) { return Slurp(base + ".err").find("control steps") != std::string::npos; });
  EXPECT_EQ(status, 143);
  const std::string err = Slurp(base + ".err");
  EXPECT_NE(err.find("asmc: note: this job simulates about 1e+11 control steps: about "), std::string::npos) << err;
  EXPECT_EQ(err.find("validate: "), std::string::npos) << "the note comes before the work: " << err;
#ifdef ASMC_WITH_MUJOCO
  // On MuJoCo a control step costs its MuJoCo steps (two RK4 steps of
  // 0.5 ms at 1 ms, about 40 us): 200 members of 30000 s are about 6e9 control
  // steps, days of work at the reduced engine's rate would be seconds.
  const std::string mj = (dir_ / "long_mujoco").string();
  EXPECT_EQ(TerminateWhen("validate --gains " + g + " --seed 3 --ensemble 200 --engine mujoco --set simulation.duration=30000",
                          mj, [&](int) { return Slurp(mj + ".err").find("control steps") != std::string::npos; }),
            143);
  const std::string mj_err = Slurp(mj + ".err");
  EXPECT_NE(mj_err.find("about 6e+09 control steps: about "), std::string::npos) << mj_err;
  EXPECT_NE(mj_err.find("at 2.5e+04 steps/s each"), std::string::npos) << mj_err;
#endif
}

// SIGTERM at three states of every command that writes files: the moment
// its program runs (before it reads its inputs), its first progress line
// (inside its work), the first entry in its output folder (while it
// writes). A stopped run exits 143 and leaves no file but those it keeps
// on purpose, each complete, or (the signal came as its outputs were
// committed) every output of a whole run; no temporary file, plot data or
// folder of its own, never some outputs but not others. A run that ended
// before the state is reached is complete instead. Each command is stopped
// at least once.
TEST_F(CliOutputTest, EveryCommandStoppedBySigtermLeavesOnlyWholeFiles) {
  const OutputInputs in = MakeInputs();
  ASSERT_FALSE(HasFailure());
  auto entries = [](const fs::path& folder) {
    std::set<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(folder))
      names.insert(fs::relative(e.path(), folder).string());
    return names;
  };
  for (const OutputCommand& c : OutputCommands(in.gains, in.auto_gains, in.log)) {
    // What the whole run writes: a signal that comes once the outputs are
    // committed leaves all of them.
    const fs::path ref = dir_ / ("ref_" + c.name);
    fs::create_directories(ref);
    ASSERT_EQ(Run(WithOut(c.args, ref.string()) + " --quiet").code, 0) << c.name;
    const std::set<std::string> whole = entries(ref);
    int stopped = 0;
    for (const char* moment : {"running", "working", "writing"}) {
      const fs::path out = dir_ / ("out_" + c.name + "_" + moment);
      fs::create_directories(out);
      const std::string err = out.string() + ".err";
      const int status = TerminateWhen(WithOut(c.args, out.string()), out.string(), [&](int pid) {
        if (std::string(moment) == "running") {
          std::error_code ec;
          return fs::read_symlink("/proc/" + std::to_string(pid) + "/exe", ec) == fs::path(ASMC_BINARY);
        }
        if (std::string(moment) == "working") return Slurp(err).find(c.name + ": ") != std::string::npos;
        return !fs::is_empty(out);
      });
      const std::string why = c.name + " stopped while " + moment + ": " + Slurp(err);
      ASSERT_TRUE(status == 143 || status == 0) << why << " (exit " << status << ")";
      stopped += status == 143;
      const bool all = entries(out) == whole;
      EXPECT_TRUE(status == 143 || all) << why << ": ended without every output";
      for (const auto& e : fs::recursive_directory_iterator(out)) {
        const std::string name = e.path().filename().string();
        EXPECT_FALSE(name[0] == '.' || name.find(".tmp") != std::string::npos ||
                     name.find("plotdata") != std::string::npos)
            << why << ": a temporary is left: " << e.path();
        if (status == 143 && !all)
          EXPECT_TRUE(c.kept_on_stop.count(name)) << why << ": left " << e.path();
        if (e.path().extension() == ".json")
          EXPECT_NO_THROW((void)nlohmann::json::parse(Slurp(e.path().string()))) << why << ": " << e.path();
        if (e.is_regular_file()) EXPECT_GT(fs::file_size(e.path()), 0u) << why << ": empty " << e.path();
      }
      if (status == 143 && !c.kept_on_stop.empty() && !fs::is_empty(out))
        EXPECT_NE(Slurp(err).find("stopped by SIGTERM"), std::string::npos) << why;
    }
    EXPECT_GE(stopped, 1) << c.name << " ended before every signal";
  }
}

// A full file system (root: a tmpfs) for every command that writes files,
// with no room at all and with room for one small file (a page): exit 2
// naming the lack of space, nothing reported as written, nothing left of
// the run (the first outputs that fitted are removed with the rest). A run
// whose every output fits the page succeeds, its files whole.
TEST_F(CliOutputTest, EveryCommandOnAFullDiskFailsAndLeavesNothing) {
  const fs::path full = dir_ / "full";
  const ScratchTmpfs tmpfs(full, "64k");
  if (!tmpfs.mounted()) GTEST_SKIP() << "needs root to mount a tmpfs";
  const OutputInputs in = MakeInputs();
  ASSERT_FALSE(HasFailure());
  const std::string fill = (full / "fill").string();
  for (const char* room : {"none", "small"}) {
    // Fill to the last block, then free what the level leaves: one page,
    // room for a small document but not for a figure or a log.
    std::filesystem::remove(fill);
    (void)std::system(("dd if=/dev/zero of=" + fill + " bs=4k count=100 2>/dev/null").c_str());
    if (std::string(room) == "small") fs::resize_file(fill, fs::file_size(fill) - 4096);
    int failed = 0;
    for (const OutputCommand& c : OutputCommands(in.gains, in.auto_gains, in.log)) {
      const std::string args = WithOut(c.args, (full / "o").string()) + " --quiet";
      const Result r = Run(args);
      const std::string why = c.name + " with " + room + " room: " + r.err;
      if (r.code == 0 && std::string(room) == "small") {
        std::size_t files = 0;
        for (const auto& e : fs::recursive_directory_iterator(full / "o"))
          if (e.is_regular_file()) {
            ++files;
            EXPECT_GT(fs::file_size(e.path()), 0u) << why << e.path();
            if (e.path().extension() == ".json")
              EXPECT_NO_THROW((void)nlohmann::json::parse(Slurp(e.path().string()))) << why << e.path();
          }
        EXPECT_EQ(files, 1u) << why << ": more than a page fitted";
        fs::remove_all(full / "o");
        continue;
      }
      ++failed;
      EXPECT_EQ(r.code, 2) << why;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << why;
      EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << why;
      EXPECT_EQ(r.out.find("wrote"), std::string::npos) << why << r.out;
      std::vector<std::string> left;
      for (const auto& e : fs::recursive_directory_iterator(full))
        if (e.path() != fs::path(fill)) left.push_back(e.path().string());
      EXPECT_TRUE(left.empty()) << why << ": left " << left.front();
      for (const auto& p : left) fs::remove_all(p);
    }
    EXPECT_GE(failed, 8) << room << ": most commands write more than a page";
  }
}

// SIGTERM while reproduce writes its folder, at the moment the folder
// appears (a state, not a time): the process ends by the signal and the
// folders it made are gone with their files.
TEST_F(CliTest, ASignalDuringReproduceLeavesNoFolder) {
  const fs::path out = dir_ / "paper" / "figures";
  const std::string pid = (dir_ / "pid").string(), code = (dir_ / "code").string();
  const std::string launch = "sh -c '" + std::string(ASMC_BINARY) + " reproduce --quiet --out " + out.string() +
                             " >/dev/null 2>&1 & echo $! > " + pid + "; wait $!; echo $? > " + code + "' &";
  ASSERT_EQ(std::system(launch.c_str()), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out) && !fs::exists(code) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_TRUE(fs::exists(out)) << "reproduce ended before its folder appeared";
  ASSERT_EQ(std::system(("kill -TERM $(cat " + pid + ")").c_str()), 0);
  while (!(fs::exists(code) && !Slurp(code).empty())) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const int status = std::atoi(Slurp(code).c_str());
  if (status == 0) GTEST_SKIP() << "reproduce finished before the signal reached it";
  EXPECT_EQ(status, 143);
  EXPECT_FALSE(fs::exists(dir_ / "paper")) << "a folder the run made is left";
}

/// The battery: at least one bad input of every subcommand
/// (CliTest.EveryCommandHasHelpDocsABatteryRowAndAPythonBinding checks it).
const std::vector<CommandCase> kCommandCases = {
        CommandCase{"SimInflateNoPlant", "simulate --inflate 3", "--inflate"},
        CommandCase{"ValidateMoreRunsThanMemory",
                    "validate --gains {gains} --seed 3 --ensemble 10000000 --baseline scenario --baseline scenario"
                    " --baseline scenario --baseline scenario --baseline scenario --baseline scenario --baseline scenario"
                    " --baseline scenario --baseline scenario --out {dir}/v.json",
                    "--ensemble: 1e+08 member runs held at once need about"},
        CommandCase{"SimInflateNegative", "simulate --inflate -1", "--inflate"},
        CommandCase{"SimBadConditions", "simulate --gains {gains} --conditions maybe", "--conditions"},
        CommandCase{"SimMissingPlant", "simulate --plant {dir}/none.json", "none.json"},
        CommandCase{"SimMissingNominal", "simulate --nominal {dir}/none.json", "none.json"},
        CommandCase{"SimPlantIsLog", "simulate --plant {log}", "log.csv"},
        CommandCase{"SimGainsIsLog", "simulate --gains {log}", "log.csv"},
        CommandCase{"SimSetNoEquals", "simulate --set plant.m_c", "--set"},
        CommandCase{"SimSetUnknown", "simulate --set plant.mass=3", "plant.mass"},
        CommandCase{"SimSetNotNumber", "simulate --set plant.m_c=heavy", "plant.m_c"},
        CommandCase{"SimSetIn", "simulate --set plant.m_c=.in", "plant.m_c"},
        CommandCase{"SimSetHugeMass", "simulate --set plant.m_c=1e308", "plant.m_c"},
        CommandCase{"SimSetNegativeWidth", "simulate --set controller.switching=sat --set controller.width=-1", "controller.width"},
        CommandCase{"SimSetLambdaZero", "simulate --set controller.lambda=0", "controller.lambda"},
        CommandCase{"SimSetBadType", "simulate --set controller.type=pid", "controller.type"},
        CommandCase{"SimSetKinitOutside", "simulate --set controller.k_init=[100,20]", "k_init"},
        CommandCase{"SimSetGammaNegative", "simulate --set controller.gamma=-1", "controller.gamma"},
        CommandCase{"SimSetEpsilonZero", "simulate --set controller.epsilon=0", "controller.epsilon"},
        CommandCase{"SimSetSubstepsZero", "simulate --set simulation.substeps=0", "simulation.substeps"},
        CommandCase{"SimSetTrajectoryUnknown", "simulate --set trajectory.type=spiral", "trajectory.type"},
        CommandCase{"SimSetNoiseNegative", "simulate --set simulation.noise.position=-1", "simulation.noise.position"},
        CommandCase{"SimSetTorqueLimitNegative", "simulate --set simulation.torque_limit=-5", "simulation.torque_limit"},
        CommandCase{"SimSetSeedNegative", "simulate --set record.seed=-1", "record.seed"},
        CommandCase{"SimSetRecordRateZero", "simulate --record-log {dir}/r.csv --set record.sample_rate=0", "record.sample_rate"},
        CommandCase{"SimUnknownFlag", "simulate --bogus", "--bogus"},
        CommandCase{"SimExtraArgument", "simulate extra", "extra"},
        CommandCase{"SimScenarioFolder", "simulate --scenario {dir}", "cannot read scenario file: it is a folder"},
        CommandCase{"SimUnknownBuiltin", "simulate --scenario paper-square", "paper-square"},
        CommandCase{"SimMetricsUnderFile", "simulate --metrics {log}/m.json", "--metrics"},
        CommandCase{"SimPlotIsFile", "simulate --plot {log}", "--plot"},
        CommandCase{"SimMetricsEmpty", "simulate --metrics ''", "--metrics: must not be empty"},
        CommandCase{"SimPlotEmpty", "simulate --plot ''", "--plot: must not be empty"},
        CommandCase{"SimGainsNumberOutOfRange", "simulate --gains {dir}/big.json", "big.json: lambda: a number out of range"},
        CommandCase{"SimSameOutTwice", "simulate --out {dir}/a.csv --record-log {dir}/a.csv", "--record-log"},
        CommandCase{"RepSatWidthZero", "reproduce --out {dir}/rep --sat-width 0", "--sat-width"},
        CommandCase{"RepSatWidthNaN", "reproduce --out {dir}/rep --sat-width nan", "--sat-width"},
        CommandCase{"RepThreadsNegative", "reproduce --out {dir}/rep --threads -3", "--threads"},
        CommandCase{"RepOutIsFile", "reproduce --out {log}", "--out"},
        CommandCase{"RepUnknownFlag", "reproduce --seed 3", "--seed"},
        CommandCase{"ScenUnknown", "scenarios --show paper-square", "paper-square"},
        CommandCase{"ScenExtra", "scenarios --show", "--show"},
        CommandCase{"TuneBudgetZero", "tune --set simulation.duration=2 --budget 0", "--budget"},
        CommandCase{"TuneBudgetText", "tune --set simulation.duration=2 --budget many", "--budget"},
        CommandCase{"TuneEnsembleZero", "tune --set simulation.duration=2 --ensemble 0", "--ensemble"},
        CommandCase{"TuneSeedNegative", "tune --set simulation.duration=2 --seed -1", "--seed"},
        CommandCase{"TuneSeedTooLarge", "tune --set simulation.duration=2 --seed 18446744073709551616", "--seed"},
        CommandCase{"TuneSeedHex", "tune --set simulation.duration=2 --seed 0x10", "--seed"},
        CommandCase{"TuneThreadsNegative", "tune --set simulation.duration=2 --threads -1", "--threads"},
        CommandCase{"TuneMaxTimeNegative", "tune --set simulation.duration=2 --max-time -1", "--max-time"},
        CommandCase{"TuneMaxTimeNaN", "tune --set simulation.duration=2 --max-time nan", "--max-time"},
        CommandCase{"TuneAlgorithmUnknown", "tune --set simulation.duration=2 --algorithm GN_NOPE", "--algorithm"},
        CommandCase{"TuneAlgorithmGradient", "tune --set simulation.duration=2 --algorithm LD_LBFGS", "--algorithm"},
        CommandCase{"TuneControllerUnknown", "tune --set simulation.duration=2 --controller pid", "--controller"},
        CommandCase{"TuneObjectiveUnknown", "tune --set simulation.duration=2 --objective speed", "--objective"},
        CommandCase{"TuneResumeNoCheckpoint", "tune --set simulation.duration=2 --resume", "--resume"},
        CommandCase{"TuneAdversarialZero", "tune --set simulation.duration=2 --adversarial 0", "--adversarial"},
        CommandCase{"TuneParetoOneMetric", "tune --set simulation.duration=2 --pareto tail_rms", "--pareto"},
        CommandCase{"TuneParetoUnknown", "tune --set simulation.duration=2 --pareto tail_rms,speed", "--pareto"},
        CommandCase{"TuneParetoPointsZero", "tune --set simulation.duration=2 --pareto tail_rms,chattering --pareto-points 0", "--pareto-points"},
        CommandCase{"TuneConfigMissing", "tune --set simulation.duration=2 --config {dir}/none.yaml", "none.yaml"},
        CommandCase{"TuneConfigIsLog", "tune --set simulation.duration=2 --config {log}", "log.csv"},
        CommandCase{"TuneOutEmpty", "tune --set simulation.duration=2 --out ''", "--out"},
        CommandCase{"TuneOutFolder", "tune --set simulation.duration=2 --out {dir}", "--out"},
        CommandCase{"TuneCheckpointSameAsOut", "tune --set simulation.duration=2 --out {dir}/g.json --checkpoint {dir}/g.json", "--checkpoint"},
        CommandCase{"TuneTraceUnderFile", "tune --set simulation.duration=2 --trace {log}/t.csv", "--trace"},
        CommandCase{"TuneResumeMissing", "tune --set simulation.duration=2 --checkpoint {dir}/none.json --resume", "none.json"},
        CommandCase{"TuneResumeFromLog", "tune --set simulation.duration=2 --checkpoint {log} --resume", "log.csv"},
        CommandCase{"TuneInflateNoPlant", "tune --set simulation.duration=2 --inflate 2", "--inflate"},
        CommandCase{"TuneCheckpointEveryAlone", "tune --set simulation.duration=2 --checkpoint-every 1", "--checkpoint-every: needs --checkpoint"},
        CommandCase{"TuneCheckpointEveryNegative", "tune --set simulation.duration=2 --checkpoint {dir}/ck.json --checkpoint-every -1", "--checkpoint-every"},
        CommandCase{"TuneUnknownFlag", "tune --set simulation.duration=2 --budgets 3", "--budgets"},
        CommandCase{"ValNoGains", "validate --seed 3", "--gains"},
        CommandCase{"ValNoSeed", "validate --gains {gains}", "--seed"},
        CommandCase{"ValSeedNegative", "validate --gains {gains} --seed -4", "--seed"},
        CommandCase{"ValEnsembleZero", "validate --gains {gains} --seed 3 --ensemble 0", "--ensemble"},
        CommandCase{"ValThreadsNegative", "validate --gains {gains} --seed 3 --threads -1", "--threads"},
        CommandCase{"ValBetaOne", "validate --gains {gains} --seed 3 --beta 1", "--beta"},
        CommandCase{"ValBetaNaN", "validate --gains {gains} --seed 3 --beta nan", "--beta"},
        CommandCase{"ValTailNegative", "validate --gains {gains} --seed 3 --tail-tolerance -1", "--tail-tolerance"},
        CommandCase{"ValTorqueNegative", "validate --gains {gains} --seed 3 --torque-limit -2", "--torque-limit"},
        CommandCase{"ValLimitUnknown", "validate --gains {gains} --seed 3 --limit speed=3", "--limit"},
        CommandCase{"ValLimitNoValue", "validate --gains {gains} --seed 3 --limit chattering", "--limit"},
        CommandCase{"ValLongHorizonNegative", "validate --gains {gains} --seed 3 --long-horizon -1", "--long-horizon"},
        CommandCase{"ValLongMembersNegative", "validate --gains {gains} --seed 3 --long-members -1", "--long-members"},
        CommandCase{"ValBaselineMissing", "validate --gains {gains} --seed 3 --baseline {dir}/none.json", "none.json"},
        CommandCase{"ValBaselineBadKey", "validate --gains {gains} --seed 3 --baseline scenario,speed=3", "speed"},
        CommandCase{"ValObjectiveUnknown", "validate --gains {gains} --seed 3 --objective speed", "--objective"},
        CommandCase{"ValGainsMissing", "validate --gains {dir}/none.json --seed 3", "none.json"},
        CommandCase{"ValGainsDevice", "validate --gains /dev/null --seed 3", "/dev/null"},
        CommandCase{"ValOutSameAsMarkdown", "validate --gains {gains} --seed 3 --out {dir}/r.json --markdown {dir}/r.json", "--markdown"},
        CommandCase{"ValPlotIsFile", "validate --gains {gains} --seed 3 --plot {log}", "--plot"},
        CommandCase{"StressNoGains", "stress", "--gains"},
        CommandCase{"StressBudgetZero", "stress --gains {gains} --budget 0", "--budget"},
        CommandCase{"StressSeedNegative", "stress --gains {gains} --seed -1", "--seed"},
        CommandCase{"StressSampledZero", "stress --gains {gains} --sampled 0", "--sampled"},
        CommandCase{"StressSampledSeedText", "stress --gains {gains} --sampled-seed abc", "--sampled-seed"},
        CommandCase{"StressTargetUnknown", "stress --gains {gains} --target speed", "--target"},
        CommandCase{"StressAlgorithmUnknown", "stress --gains {gains} --algorithm GN_NOPE", "--algorithm"},
        CommandCase{"StressThreadsNegative", "stress --gains {gains} --threads -2", "--threads"},
        CommandCase{"StressMaxTimeNegative", "stress --gains {gains} --max-time -3", "--max-time"},
        CommandCase{"StressResumeNoCheckpoint", "stress --gains {gains} --resume", "--resume"},
        CommandCase{"StressLimitUnknown", "stress --gains {gains} --limit speed=3", "--limit"},
        CommandCase{"StressConfigMissing", "stress --gains {gains} --config {dir}/none.yaml", "none.yaml"},
        CommandCase{"StressOutFolder", "stress --gains {gains} --out {dir}", "--out"},
        CommandCase{"StressCheckpointSameAsOut", "stress --gains {gains} --out {dir}/s.json --checkpoint {dir}/s.json", "--checkpoint"},
        CommandCase{"StressTailNegative", "stress --gains {gains} --tail-tolerance -1", "--tail-tolerance"},
        CommandCase{"IdNoLogs", "identify", "logs is required"},
        CommandCase{"IdLogMissing", "identify {dir}/none.csv", "none.csv"},
        CommandCase{"IdLogDevice", "identify /dev/zero", "/dev/zero"},
        CommandCase{"IdHoldoutNegative", "identify {log} --holdout -0.5", "--holdout"},
        CommandCase{"IdHoldoutNaN", "identify {log} --holdout nan", "--holdout"},
        CommandCase{"IdHoldoutOne", "identify {log} --holdout 1", "--holdout"},
        CommandCase{"IdWindowNegative", "identify {log} --window -5", "--window"},
        CommandCase{"IdWindowEven", "identify {log} --window 20", "--window"},
        CommandCase{"IdOrderZero", "identify {log} --order 0", "--order"},
        CommandCase{"IdResampleNegative", "identify {log} --resample -1", "--resample"},
        CommandCase{"IdThreadsNegative", "identify {log} --threads -2", "--threads"},
        CommandCase{"IdMethodUnknown", "identify {log} --method xx", "--method"},
        CommandCase{"IdParametrisationUnknown", "identify {log} --parametrisation weird", "--parametrisation"},
        CommandCase{"IdFixUnknown", "identify {log} --fix mass=3", "--fix"},
        CommandCase{"IdFixNoValue", "identify {log} --fix F_v1", "--fix"},
        CommandCase{"IdFreeUnknown", "identify {log} --free mass", "--free"},
        CommandCase{"IdBoundReversed", "identify {log} --bound F_v1=2:1", "F_v1"},
        CommandCase{"IdPriorZeroSd", "identify {log} --prior F_v1=1:0", "--prior"},
        CommandCase{"IdCoulombWidthZero", "identify {log} --coulomb-width 0", "--coulomb-width"},
        CommandCase{"IdSegmentZero", "identify {log} --segment 0", "--segment"},
        CommandCase{"IdRestartNegative", "identify {log} --restart-every -1", "--restart-every"},
        CommandCase{"IdHorizonsBad", "identify {log} --horizons abc", "--horizons"},
        CommandCase{"IdHorizonsZero", "identify {log} --horizons 0", "--horizons"},
        CommandCase{"IdSubstepsNegative", "identify {log} --substeps -1", "--substeps"},
        CommandCase{"IdStartsNegative", "identify {log} --starts -1", "--starts"},
        CommandCase{"IdLossUnknown", "identify {log} --loss square", "--loss"},
        CommandCase{"IdSpreadUnknown", "identify {log} --spread bootstrap", "--spread"},
        CommandCase{"IdThresholdNegative", "identify {log} --determined-threshold -1", "--determined-threshold"},
        CommandCase{"IdSpeedUnitUnknown", "identify {log} --speed-unit furlongs", "--speed-unit"},
        CommandCase{"IdWheelRadiusZero", "identify {log} --wheel-radius 0", "--wheel-radius"},
        CommandCase{"IdHalfTrackNegative", "identify {log} --half-track -1", "--half-track"},
        CommandCase{"IdCurrentToTorqueBad", "identify {log} --current-to-torque x", "--current-to-torque"},
        CommandCase{"IdColumnsBad", "identify {log} --columns t", "--columns"},
        CommandCase{"IdValidateOnMissing", "identify {log} --validate-on {dir}/none.csv", "none.csv"},
        CommandCase{"IdValidateOnWithHoldout", "identify {log} --validate-on {log} --holdout 0.3", "--holdout"},
        CommandCase{"IdOutEmpty", "identify {log} --out ''", "--out"},
        CommandCase{"IdOutFolder", "identify {log} --out {dir}", "--out"},
        CommandCase{"IdPlotIsFile", "identify {log} --plot {log}", "--plot"},
        CommandCase{"IdConfigMissing", "identify {log} --config {dir}/none.yaml", "none.yaml"},
        CommandCase{"IdSetUnknown", "identify {log} --set plant.mass=3", "plant.mass"},
        // An output given an input's path, in every form: the same path, a
        // relative one, a symlink, a hard link, '..', an implied output, a
        // plot folder that holds the input.
        CommandCase{"SimOutIsScenario", "simulate --scenario {scen} --out {scen}", "--out"},
        CommandCase{"SimOutIsScenarioRelative", "simulate --scenario scen.yaml --out ./scen.yaml", "--out"},
        CommandCase{"SimMetricsIsScenario", "simulate --scenario {scen} --metrics {scen}", "--metrics"},
        CommandCase{"SimMetricsIsGains", "simulate --gains {gains} --metrics {gains}", "--metrics"},
        CommandCase{"SimOutIsPlant", "simulate --plant {gains} --out {gains}", "--plant"},
        CommandCase{"SimOutIsNominal", "simulate --nominal {gains} --out {gains}", "--nominal"},
        CommandCase{"SimRecordLogIsGains", "simulate --gains {gains} --record-log {gains}", "--record-log"},
        CommandCase{"SimOutSymlinkToScenario", "simulate --scenario {scen} --out {dir}/link.yaml", "--out"},
        CommandCase{"SimOutIsScenarioViaLink", "simulate --scenario {dir}/link.yaml --out {scen}", "--out"},
        CommandCase{"SimOutHardLinkOfScenario", "simulate --scenario {scen} --out {dir}/hard.yaml", "--out"},
        CommandCase{"SimOutDotDotScenario", "simulate --scenario {scen} --out {dir}/figs/../scen.yaml", "--out"},
        CommandCase{"SimPlotFolderHoldsScenario", "simulate --scenario {dir}/figs/errors.png --plot {dir}/figs", "--plot"},
        CommandCase{"SimMetricsIsGainsHardLink", "simulate --gains {gains} --metrics {dir}/hard.json", "--metrics"},
        CommandCase{"ValOutIsGains", "validate --gains {gains} --seed 3 --out {gains}", "--out"},
        CommandCase{"ValOutIsGainsSymlink", "validate --gains {gains} --seed 3 --out {dir}/link.json", "--out"},
        CommandCase{"ValMarkdownIsBaseline", "validate --gains {gains} --seed 3 --baseline {dir}/base.json --markdown {dir}/base.json", "--markdown"},
        CommandCase{"ValOutIsBaseline", "validate --gains {gains} --seed 3 --baseline {dir}/base.json --out {dir}/base.json", "--out"},
        CommandCase{"ValOutIsScenario", "validate --gains {gains} --seed 3 --scenario {scen} --out {scen}", "--out"},
        CommandCase{"ValPlotHoldsScenario", "validate --gains {gains} --seed 3 --scenario {dir}/figs/errors.png --plot {dir}/figs", "--plot"},
        CommandCase{"TuneOutIsConfig", "tune --config {conf} --out {conf}", "--out"},
        CommandCase{"TuneCheckpointIsConfig", "tune --config {conf} --checkpoint {conf}", "--checkpoint"},
        CommandCase{"TuneTraceIsScenario", "tune --scenario {scen} --trace {scen}", "--trace"},
        CommandCase{"TuneImpliedTraceIsScenario", "tune --scenario {dir}/g.trace.csv --out {dir}/g.json", "--out"},
        CommandCase{"TuneImpliedTraceFigureIsScenario", "tune --scenario {dir}/g2.trace.png --out {dir}/g2.json", "--out"},
        CommandCase{"TuneImpliedFrontCsvIsScenario", "tune --scenario {dir}/f.front.csv --pareto tail_rms,chattering --out {dir}/f.json", "--out"},
        CommandCase{"TuneImpliedFrontPngIsScenario", "tune --scenario {dir}/f.front.png --pareto tail_rms,chattering --out {dir}/f.json", "--out"},
        CommandCase{"TuneOutIsPlant", "tune --plant {gains} --out {gains}", "--out"},
        CommandCase{"TuneOutHardLinkOfPlant", "tune --plant {gains} --out {dir}/hard.json", "--out"},
        CommandCase{"TuneCheckpointSymlinkToPlant", "tune --plant {gains} --checkpoint {dir}/link.json", "--checkpoint"},
        CommandCase{"TuneOutIsConfigDotDot", "tune --config {conf} --out {dir}/figs/../conf.yaml", "--out"},
        CommandCase{"StressOutIsGains", "stress --gains {gains} --out {gains}", "--out"},
        CommandCase{"StressMarkdownIsGains", "stress --gains {gains} --markdown {gains}", "--markdown"},
        CommandCase{"StressTraceIsGains", "stress --gains {gains} --trace {gains}", "--trace"},
        CommandCase{"StressCheckpointIsGainsLink", "stress --gains {gains} --checkpoint {dir}/link.json", "--checkpoint"},
        CommandCase{"StressImpliedTraceIsConfig", "stress --gains {gains} --config {dir}/s.trace.csv --out {dir}/s.json", "--out"},
        CommandCase{"StressPlotHoldsScenario", "stress --gains {gains} --scenario {dir}/figs/errors.png --plot {dir}/figs", "--plot"},
        CommandCase{"IdOutIsLog", "identify {log} --out {log}", "--out"},
        CommandCase{"IdOutIsConfig", "identify {log} --config {dir}/ident.yaml --out {dir}/ident.yaml", "--out"},
        CommandCase{"IdOutIsValidateOn", "identify {log} --validate-on {dir}/log2.csv --out {dir}/log2.csv", "--out"},
        CommandCase{"IdOutSymlinkToLog", "identify {log} --out {dir}/link.csv", "--out"},
        CommandCase{"IdPlotHoldsLog", "identify {dir}/figs/errors.png --plot {dir}/figs", "--plot"},
        CommandCase{"SimRecordLogIsLogLink", "simulate --scenario {log} --record-log {dir}/link.csv", "--record-log"},
        // The same input twice.
        CommandCase{"IdSameLogTwice", "identify {log} {log}", "given twice"},
        CommandCase{"IdSameLogViaSymlink", "identify {log} {dir}/link.csv", "given twice"},
        CommandCase{"IdLogAlsoHeldOut", "identify {log} --validate-on {log}", "given twice"},
        CommandCase{"IdHeldOutTwice", "identify {log} --validate-on {dir}/log2.csv --validate-on {dir}/log2.csv", "given twice"},
        // Partial or odd lists in --set.
        CommandCase{"SimSetPartialList", "simulate --set 'controller.lambda=[1,'", "not a complete YAML list"},
        CommandCase{"SimSetListWithNaN", "simulate --set 'controller.lambda=[1,.nan]'", ".nan"},
        CommandCase{"SimSetNestedList", "simulate --set 'controller.lambda=[[1],[2]]'", "controller.lambda"},
        CommandCase{"SimSetListTooLong", "simulate --set 'controller.lambda=[1,2,3]'", "controller.lambda"},
        CommandCase{"SimSetUnclosedMap", "simulate --set 'plant={m_c: 3'", "--set"},
        // Integers in float syntax: 1e3 is a whole number, 1.5 is not.
        CommandCase{"TuneBudgetFraction", "tune --set simulation.duration=2 --budget 1.5", "must be a whole number"},
        CommandCase{"TuneBudgetHugeFloat", "tune --set simulation.duration=2 --budget 1e300", "--budget"},
        CommandCase{"TuneEnsembleFraction", "tune --set simulation.duration=2 --ensemble 2.5", "--ensemble"},
        CommandCase{"TuneParetoPointsFraction", "tune --set simulation.duration=2 --pareto tail_rms,chattering --pareto-points 3.5", "--pareto-points"},
        CommandCase{"TuneAdversarialFraction", "tune --set simulation.duration=2 --adversarial 0.5", "--adversarial"},
        CommandCase{"ValEnsembleFraction", "validate --gains {gains} --seed 3 --ensemble 9.5", "--ensemble"},
        CommandCase{"ValLongMembersFraction", "validate --gains {gains} --seed 3 --long-members 1.25", "--long-members"},
        CommandCase{"StressSampledFraction", "stress --gains {gains} --sampled 0.5", "--sampled"},
        CommandCase{"StressBudgetFraction", "stress --gains {gains} --budget 2.75", "--budget"},
        CommandCase{"RepThreadsFraction", "reproduce --out {dir}/rep --threads 1.5", "--threads"},
        CommandCase{"IdWindowFraction", "identify {log} --window 7.5", "--window"},
        CommandCase{"IdOrderFraction", "identify {log} --order 2.5", "--order"},
        CommandCase{"IdStartsFraction", "identify {log} --starts 1.5", "--starts"},
        CommandCase{"SimSetSeedFraction", "simulate --set record.seed=1.5", "record.seed"},
        // Values that are tiny rather than huge.
        CommandCase{"SimSetTinyRadius", "simulate --set plant.r=1e-320", "plant.r"},
        CommandCase{"SimSetTinyHalfTrack", "simulate --set plant.b=1e-300", "plant.b"},
        CommandCase{"SimSetTinyMass", "simulate --set plant.m_c=1e-300", "plant.m_c"},
        CommandCase{"SimSetTinyInertia", "simulate --set plant.I_zzc=5e-324", "plant.I_zzc"},
        CommandCase{"SimSetTinyCoulombWidth", "simulate --set plant.coulomb_width=1e-320", "plant.coulomb_width"},
        CommandCase{"SimSetTinyControlPeriod", "simulate --set simulation.control_period=1e-300", "simulation.control_period"},
        CommandCase{"SimSetTinyDuration", "simulate --set simulation.duration=1e-300", "simulation."},
        // Absurd sizes and empty names.
        CommandCase{"ScenShowEmpty", "scenarios --show ''", "--show: must not be empty"},
        CommandCase{"SimSetHugeHeading", "simulate --set initial.phi=1e308", "initial.phi"},
        CommandCase{"SimSetHugePosition", "simulate --set initial.x=1e7", "initial.x"},
        CommandCase{"SimSetHugeDuration", "simulate --set simulation.duration=1e12", "simulation.duration: must be at most 1e6 s"},
        CommandCase{"SimSetSeedTwoToThe64", "simulate --set record.seed=18446744073709551616", "[0, 18446744073709551615]"},
        CommandCase{"TuneSeedFraction", "tune --set simulation.duration=2 --seed 1.5", "--seed"},
        CommandCase{"IdFixOutsideBounds", "identify {log} --fix F_v1=-50", "F_v1"},
        CommandCase{"ExciteNoOut", "excite --set simulation.torque_limit=50", "--out"},
        CommandCase{"ExciteNoLimit", "excite --out {dir}/ex.csv", "--torque-limit"},
        CommandCase{"ExciteZeroDuration", "excite --torque-limit 50 --duration 0 --out {dir}/ex.csv", "--duration"},
        CommandCase{"ExciteOutIsScenario", "excite --torque-limit 50 --out {dir}/ex.csv --scenario-out {dir}/ex.csv",
                    "--scenario-out"},
        CommandCase{"ExportNoGains", "export --out {dir}/exp", "--gains"},
        CommandCase{"ExportNoOut", "export --gains {gains}", "--out"},
        CommandCase{"ExportOutIsGains", "export --gains {gains} --out {gains}", "--out"},
        CommandCase{"ExportOutHoldsScenario", "export --gains {gains} --scenario {dir}/g.trace.csv --out {dir}", "--out"},
        CommandCase{"ExportReplayZero", "export --gains {gains} --out {dir}/exp --replay-duration 0", "--replay-duration"},
        CommandCase{"ExportReplayNaN", "export --gains {gains} --out {dir}/exp --replay-duration nan", "--replay-duration"},
        CommandCase{"ExportReplayLong", "export --gains {gains} --out {dir}/exp --replay-duration 1e5", "--replay-duration"},
        CommandCase{"ExportGainsMissing", "export --gains {dir}/none.json --out {dir}/exp", "none.json"},
        CommandCase{"ExportGainsDuplicateKey", "export --gains {dir}/big.json --out {dir}/exp", "big.json"},
        CommandCase{"HilNoGains", "hil --duration 1", "--gains"},
        CommandCase{"PilNoGains", "pil --real float", "--gains"},
        CommandCase{"PilBadReal", "pil --gains {gains} --real half", "--real"},
        CommandCase{"PilDurationZero", "pil --gains {gains} --replay-duration 0", "--replay-duration"},
        CommandCase{"PilToleranceNegative", "pil --gains {gains} --tolerance -1", "--tolerance"},
        CommandCase{"HilRateZero", "hil --gains {gains} --rate 0", "--rate"},
        CommandCase{"HilRateHuge", "hil --gains {gains} --rate 1e6", "--rate"},
        CommandCase{"HilDurationNegative", "hil --gains {gains} --duration -1", "--duration"},
        CommandCase{"HilOutIsGains", "hil --gains {gains} --out {gains}", "--out"},
        CommandCase{"HilRealUnknown", "hil --gains {gains} --real half", "--real"},
        CommandCase{"HilClientSourceMissing", "hil --gains {gains} --client-source {dir}/none.c", "--client-source"},
        CommandCase{"PlantServerNoOut", "plant-server --gains {gains}", "--out"},
        CommandCase{"PlantServerPortFraction", "plant-server --gains {gains} --out {dir}/r.json --port 80.5", "--port"},
        CommandCase{"PlantServerMarkdownIsGains", "plant-server --gains {gains} --out {dir}/r.json --markdown {gains}", "--markdown"},
        CommandCase{"ScenariosMarkdownAlone", "scenarios --markdown", "--markdown: goes with --keys"},
        CommandCase{"ScenariosKeysAndShow", "scenarios --keys --show paper-circle", "--keys"},
        CommandCase{"ReportNothing", "report --out {dir}/r.html", "at least one of --gains"},
        CommandCase{"ReportNoOut", "report --gains {gains}", "--out"},
        CommandCase{"ReportOutIsGains", "report --gains {gains} --out {gains}", "--out"},
        CommandCase{"ReportOutIsTrace", "report --gains {dir}/g.json --out {dir}/g.trace.csv", "--out"},
        CommandCase{"ReportNotAGainFile", "report --gains {gains} --out {dir}/r.html", "expects a gain file"},
        CommandCase{"ReportValidationIsLog", "report --validation {log} --out {dir}/r.html", "log.csv"},
        CommandCase{"ReportStressIsGains", "report --stress {gains} --out {dir}/r.html", "expects a stress --out document"},
        CommandCase{"ReportParamsMissing", "report --params {dir}/none.json --out {dir}/r.html", "none.json"},
        CommandCase{"TuneReportIsConfig", "tune --set simulation.duration=2 --config {conf} --report {conf}", "--report"},
        CommandCase{"ValidateReportIsGains", "validate --gains {gains} --seed 5 --report {gains}", "--report"},
        CommandCase{"StressReportIsGains", "stress --gains {gains} --report {gains}", "--report"},
    CommandCase{"MapNoGains", "adaptation-map --seed 5", "--gains"},
    CommandCase{"MapNoSeed", "adaptation-map --gains {gains}", "--seed"},
    CommandCase{"MapNoComparison", "adaptation-map --gains {gains} --seed 5", "holds no comparison of laws"},
    CommandCase{"MapBadEvents", "adaptation-map --gains {gains} --seed 5 --events 1,x", "--events"},
    CommandCase{"MapTooManyEvents", "adaptation-map --gains {gains} --seed 5 --events 0,1,2,3,4,5,6,7,8,9,10,11,12",
                "--events: must list 1 to 12 scales"},
    CommandCase{"MapBudgetWithoutRetune", "adaptation-map --gains {gains} --seed 5 --budget 3", "--budget: needs --retune"},
    CommandCase{"MapZeroEnsemble", "adaptation-map --gains {gains} --seed 5 --ensemble 0", "--ensemble"},
    CommandCase{"MapOutIsGains", "adaptation-map --gains {gains} --seed 5 --out {gains}", "--out"},
    CommandCase{"PlantServerNoGains", "plant-server --out {dir}/p.json", "--gains"},
    CommandCase{"PlantServerBadPort", "plant-server --gains {gains} --out {dir}/p.json --port 70000", "--port"},
    CommandCase{"PlantServerSlowRate", "plant-server --gains {gains} --out {dir}/p.json --rate 1", "--rate"},
    // Reads that fail are named as read errors, empty and two-document
    // files are refused, whichever command reads them.
    CommandCase{"SimEmptyScenario", "simulate --scenario {dir}/empty.yaml --out {dir}/o.csv", "empty.yaml: empty"},
    CommandCase{"SimCommentsScenario", "simulate --scenario {dir}/comments.yaml --metrics {dir}/m.json",
                "comments.yaml: empty (no keys, or only comments)"},
    CommandCase{"SimTwoDocuments", "simulate --scenario {dir}/two.yaml --metrics {dir}/m.json",
                "two.yaml:3: a second YAML document"},
    CommandCase{"SimScenarioReadError", "simulate --scenario /proc/self/mem --metrics {dir}/m.json",
                "/proc/self/mem: cannot read scenario file: read error (Input/output error)"},
    CommandCase{"SimGainsReadError", "simulate --gains /proc/self/mem --metrics {dir}/m.json", "read error"},
    CommandCase{"ValidateGainsReadError", "validate --gains /proc/self/mem --seed 1 --out {dir}/v.json",
                "/proc/self/mem: cannot read gain file: read error"},
    CommandCase{"ValidateEmptyScenario", "validate --gains {gains} --scenario {dir}/empty.yaml --seed 1", "empty"},
    CommandCase{"TuneEmptyConfig", "tune --config {dir}/empty.yaml --out {dir}/g.json", "empty.yaml: empty"},
    CommandCase{"TuneTwoDocumentConfig", "tune --config {dir}/two.yaml --out {dir}/g.json", "a second YAML document"},
    CommandCase{"TuneConfigReadError", "tune --config /proc/self/mem --out {dir}/g.json", "read error"},
    CommandCase{"TuneEmptyScenario", "tune --scenario {dir}/comments.yaml --out {dir}/g.json", "empty"},
    CommandCase{"StressEmptyConfig", "stress --gains {gains} --config {dir}/empty.yaml", "empty.yaml: empty"},
    CommandCase{"StressGainsReadError", "stress --gains /proc/self/mem", "read error"},
    CommandCase{"IdentifyEmptyConfig", "identify {log} --config {dir}/empty.yaml --out {dir}/p.json", "empty"},
    CommandCase{"IdentifyTwoDocumentConfig", "identify {log} --config {dir}/two.yaml --out {dir}/p.json",
                "a second YAML document"},
    CommandCase{"IdentifyLogReadError", "identify /proc/self/mem --out {dir}/p.json", "read error"},
    CommandCase{"ExportGainsReadError", "export --gains /proc/self/mem --out {dir}/c", "read error"},
    CommandCase{"ReportGainsReadError", "report --gains /proc/self/mem --out {dir}/r.html", "read error"},
    CommandCase{"MapGainsReadError", "adaptation-map --gains /proc/self/mem --seed 5", "read error"},
    CommandCase{"HilGainsReadError", "hil --gains /proc/self/mem", "read error"},
    CommandCase{"PilGainsReadError", "pil --gains /proc/self/mem --out {dir}/p.json", "read error"},
    CommandCase{"PlantServerGainsReadError", "plant-server --gains /proc/self/mem --out {dir}/p.json", "read error"},
    CommandCase{"ExciteEmptyScenario", "excite --scenario {dir}/empty.yaml --out {dir}/e.csv", "empty"},
    CommandCase{"ReproduceEmptyScenario", "reproduce --scenario {dir}/empty.yaml --out {dir}/paper", "empty"},
    // Work that cannot be held is refused before it starts.
    CommandCase{"SimLoggedRunTooLong", "simulate --set simulation.duration=1e6 --out {dir}/o.csv",
                "a logged run may hold"},
    CommandCase{"SimPlottedRunTooLong", "simulate --set simulation.duration=1e6 --plot {dir}/p", "a logged run may hold"},
    CommandCase{"SimRecordTooLong", "simulate --record-log {dir}/r.csv --set record.duration=1e8",
                "record.duration"},
    // Outputs that cannot be written through.
    CommandCase{"SimOutFifoNobodyReads", "simulate --set simulation.duration=1 --metrics {dir}/fifo",
                "nothing reads this FIFO"},
    // A recommendation rule outside what it allows.
    CommandCase{"TuneRecommendationFewMembers", "tune --controller auto --config {dir}/rec-few.yaml --out {dir}/g.json",
                "recommendation.members"},
    CommandCase{"TuneRecommendationLevel", "tune --controller auto --config {dir}/rec-level.yaml --out {dir}/g.json",
                "recommendation.level"},
    CommandCase{"TuneRecommendationMargin", "tune --controller auto --config {dir}/rec-margin.yaml --out {dir}/g.json",
                "recommendation.margin"},
    CommandCase{"TuneRecommendationResamples",
                "tune --controller auto --config {dir}/rec-resamples.yaml --out {dir}/g.json",
                "recommendation.resamples"},
    CommandCase{"VersionWithJunk", "--version junk", "--version takes nothing after it"},
    // Every other input read through the same path.
    CommandCase{"StressTwoDocumentConfig", "stress --gains {gains} --config {dir}/two.yaml", "a second YAML document"},
    CommandCase{"ValidateTwoDocumentScenario", "validate --gains {gains} --conditions scenario --scenario "
                "{dir}/two.yaml --seed 1", "a second YAML document"},
    CommandCase{"ExciteTwoDocuments", "excite --scenario {dir}/two.yaml --out {dir}/e.csv", "a second YAML document"},
    CommandCase{"MapEmptyScenario", "adaptation-map --gains {gains} --seed 5 --scenario {dir}/empty.yaml", "empty"},
    CommandCase{"HilEmptyScenario", "hil --gains {gains} --conditions scenario --scenario {dir}/comments.yaml",
                "empty"},
    CommandCase{"PlantServerTwoDocuments", "plant-server --gains {gains} --out {dir}/p.json --conditions scenario "
                "--scenario {dir}/two.yaml", "a second YAML document"},
    CommandCase{"ReportValidationReadError", "report --validation /proc/self/mem --out {dir}/r.html", "read error"},
    CommandCase{"ReportStressReadError", "report --stress /proc/self/mem --out {dir}/r.html", "read error"},
    CommandCase{"ReportParamsReadError", "report --params /proc/self/mem --out {dir}/r.html", "read error"},
    CommandCase{"ValidateBaselineReadError", "validate --gains {gains} --seed 1 --baseline /proc/self/mem",
                "read error"},
    CommandCase{"TunePlantReadError", "tune --plant /proc/self/mem --out {dir}/g.json", "read error"},
    CommandCase{"SimNominalReadError", "simulate --nominal /proc/self/mem --metrics {dir}/m.json", "read error"},
    CommandCase{"IdentifyValidateOnReadError", "identify {log} --validate-on /proc/self/mem --out {dir}/p.json",
                "read error"},
    CommandCase{"SimLogToFifoNobodyReads", "simulate --set simulation.duration=1 --out {dir}/fifo",
                "nothing reads this FIFO"},
    // A folder that cannot be made is refused before the job runs.
    CommandCase{"ValidateOutFolderCannotBeMade", "validate --gains {gains} --seed 1 --out /proc/asmc-none/v.json",
                "--out: '/proc/asmc-none/v.json': cannot create the folder '/proc/asmc-none'"},
    CommandCase{"SimPlotFolderCannotBeMade", "simulate --plot /proc/asmc-none/figs", "cannot create the folder"},
    // Fault flags stand for their faults.* keys, with the keys' checks.
    CommandCase{"HilLossAboveOne", "hil --gains {gains} --loss 1.5", "--loss: faults.loss: must be a probability"},
    CommandCase{"HilOnMissUnknown", "hil --gains {gains} --on-miss never", "--on-miss: faults.on_miss: must be one of"},
    CommandCase{"HilJitterNotANumber", "hil --gains {gains} --jitter soon", "--jitter"},
    CommandCase{"PlantServerStaleNegative", "plant-server --gains {gains} --out {dir}/p.json --stale -0.1",
                "--stale: faults.stale"},
    CommandCase{"PlantServerTimeoutNegative", "plant-server --gains {gains} --out {dir}/p.json --timeout -1",
                "--timeout: faults.timeout"}};

INSTANTIATE_TEST_SUITE_P(
    Commands, CliEveryCommandBadInputTest, ::testing::ValuesIn(kCommandCases),
    [](const ::testing::TestParamInfo<CommandCase>& p) { return std::string(p.param.name); });

// The recipe of a new subcommand (docs/architecture.md): every command that
// asmc --help lists has its own help, is documented (an `asmc NAME` in the
// docs), has a row in the bad-input battery above and a Python binding
// (asmc.NAME in python/asmc/__init__.py), but for the HTML page, the
// command line's own (cli/report.cc).
TEST_F(CliTest, EveryCommandHasHelpDocsABatteryRowAndAPythonBinding) {
  const Result top = Run("--help");
  ASSERT_EQ(top.code, 0) << top.err;
  std::vector<std::string> commands;
  ASSERT_NE(top.out.find("Subcommands:"), std::string::npos) << top.out;
  std::istringstream lines(top.out.substr(top.out.find("Subcommands:")));
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("  ", 0) == 0 && line.size() > 2 && line[2] != ' ') commands.push_back(line.substr(2, line.find(' ', 2) - 2));
  ASSERT_GE(commands.size(), 10u) << top.out;
  std::string docs;
  for (const auto& e : fs::directory_iterator(fs::path(ASMC_SOURCE_DIR) / "docs"))
    if (e.path().extension() == ".md") docs += Slurp(e.path().string());
  docs += Slurp(std::string(ASMC_SOURCE_DIR) + "/README.md");
  const std::string python = Slurp(std::string(ASMC_SOURCE_DIR) + "/python/asmc/__init__.py");
  for (const std::string& name : commands) {
    const Result help = Run(name + " --help");
    EXPECT_EQ(help.code, 0) << name << ": " << help.err;
    EXPECT_NE(help.out.find("Options:"), std::string::npos) << name << " --help shows no options:\n" << help.out;
    EXPECT_NE(docs.find("asmc " + name), std::string::npos) << name << ": no `asmc " << name << "` in docs/ or README.md";
    EXPECT_TRUE(std::any_of(kCommandCases.begin(), kCommandCases.end(),
                            [&](const CommandCase& c) { return std::string(c.args).rfind(name + " ", 0) == 0; }))
        << name << ": no row in kCommandCases, the bad-input battery";
    std::string binding = name;
    std::replace(binding.begin(), binding.end(), '-', '_');
    if (name != "report") {
      EXPECT_NE(python.find("\ndef " + binding + "("), std::string::npos) << name << ": no asmc." << binding << " in Python";
    }
  }
}
#endif

#ifdef ASMC_WITH_TUNING
// Hostile files, one per case, named {file} in the arguments: YAML alias
// bombs, deep nesting, NUL bytes, duplicate JSON keys, absurd or tiny
// values, logs with no excitation. Each is refused with one line within a
// bounded walk (the command runs under a 20 s timeout, far above the
// fraction of a second a refusal takes, so a hang fails the case).
using namespace std::string_literals;

struct HostileFile {
  const char* name;
  const char* file;
  std::string content;
  const char* args;
  const char* expect;
};

void PrintTo(const HostileFile& h, std::ostream* os) { *os << h.name; }

class CliHostileFileTest : public CliTest, public ::testing::WithParamInterface<HostileFile> {};

TEST_P(CliHostileFileTest, RefusedInOneLineNothingWritten) {
  const HostileFile& h = GetParam();
  const std::string gains = Write("good.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "tanh", "width": 0.05})");
  const std::string file = Write(h.file, h.content);
  std::string args = h.args;
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"{file}", file}, {"{gains}", gains}})
    for (std::size_t at = args.find(key); at != std::string::npos; at = args.find(key, at + value.size()))
      args.replace(at, key.size(), value);
  const Result r = RunShell("cd " + dir_.string() + " && timeout 20 " + std::string(ASMC_BINARY) + " " + args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("asmc: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(h.expect), std::string::npos) << args << "\n" << r.err;
  EXPECT_EQ(Slurp(file), h.content);
  const std::vector<std::string> left = Outputs({gains, file});
  EXPECT_TRUE(left.empty()) << args << " left " << left.front();
}

/// A billion-laughs YAML: `levels` anchors, each a list of nine aliases of
/// the one before, under `key`.
std::string AliasBomb(int levels, const std::string& key) {
  std::string s = "a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int k = 1; k <= levels; ++k) {
    s += "a" + std::to_string(k) + ": &a" + std::to_string(k) + " [";
    for (int j = 0; j < 9; ++j) s += (j ? ", *a" : "*a") + std::to_string(k - 1);
    s += "]\n";
  }
  return s + key + ": *a" + std::to_string(levels) + "\n";
}

std::string Nested(int depth, bool maps) {
  std::string s;
  for (int k = 0; k < depth; ++k) s += maps ? "{a: " : "[";
  s += "1";
  for (int k = 0; k < depth; ++k) s += maps ? "}" : "]";
  return s;
}

/// A 3 s wheel log at 100 Hz whose columns follow `row(k)`.
template <class Row>
std::string WheelLogText(Row row) {
  std::string s = "t,omega1,omega2,tau1,tau2\n";
  for (int k = 0; k < 300; ++k) s += std::to_string(0.01 * k) + "," + row(k) + "\n";
  return s;
}

const std::string kGainsWithDuplicate = R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "tanh", "width": 0.05, "lambda": [3, 3]})";

INSTANTIATE_TEST_SUITE_P(
    Files, CliHostileFileTest,
    ::testing::Values(
        HostileFile{"ScenarioAliasBombTen", "bomb.yaml", AliasBomb(10, "plant"), "simulate --scenario {file} --out r.csv",
                    "values once its YAML aliases"},
        HostileFile{"ScenarioAliasBombNine", "bomb.yaml", AliasBomb(9, "plant"), "simulate --scenario {file}",
                    "values once its YAML aliases"},
        HostileFile{"ScenarioAliasBombSix", "bomb.yaml", AliasBomb(6, "controller"), "simulate --scenario {file}",
                    "values once its YAML aliases"},
        HostileFile{"TuneConfigAliasBomb", "bomb.yaml", AliasBomb(9, "search"), "tune --config {file} --out g.json",
                    "values once its YAML aliases"},
        HostileFile{"StressConfigAliasBomb", "bomb.yaml", AliasBomb(9, "search"), "stress --gains {gains} --config {file}",
                    "values once its YAML aliases"},
        HostileFile{"IdentifyConfigAliasBomb", "bomb.yaml", AliasBomb(9, "columns"),
                    "identify {gains} --config {file} --out p.json", "values once its YAML aliases"},
        HostileFile{"ScenarioNestedLists", "deep.yaml", "plant: " + Nested(200, false) + "\n", "simulate --scenario {file}",
                    "levels deep"},
        HostileFile{"ScenarioNestedMaps", "deep.yaml", "plant: " + Nested(200, true) + "\n", "simulate --scenario {file}",
                    "levels deep"},
        HostileFile{"ScenarioNestedBlock", "deep.yaml",
                    [] {
                      std::string s;
                      for (int k = 0; k < 60; ++k) s += std::string(static_cast<std::size_t>(2 * k), ' ') + "a:\n";
                      return s + std::string(120, ' ') + "1\n";
                    }(),
                    "simulate --scenario {file}", "levels deep"},
        HostileFile{"TuneConfigNested", "deep.yaml", "search: " + Nested(100, true) + "\n", "tune --config {file}",
                    "levels deep"},
        HostileFile{"ScenarioNulByte", "nul.yaml", "plant:\n  m_c: 9\0\n"s, "simulate --scenario {file}",
                    "nul.yaml:2: a NUL byte"},
        HostileFile{"ScenarioStrayComma", "comma.yaml", ",", "simulate --scenario {file}",
                    "comma.yaml:1:1: YAML syntax error: a ',' outside [ ] or { }"},
        HostileFile{"ScenarioCommaAfterAList", "comma.yaml", "[1, 2],\n", "simulate --scenario {file}",
                    "comma.yaml:1:7: YAML syntax error: a ',' outside [ ] or { }"},
        HostileFile{"TuneConfigCommaAfterAMap", "comma.yaml", "{search: {budget: 3}} # x\n,\n",
                    "tune --config {file}", "comma.yaml:2:1: YAML syntax error: a ','"},
        HostileFile{"TuneConfigNulByte", "nul.yaml", "search: {budget: 3}\n\0"s, "tune --config {file}",
                    "a NUL byte"},
        HostileFile{"GainsNulByte", "nul.json", "{\"lambda\": [2,\0 2]}"s, "simulate --gains {file}",
                    "nul.json"},
        HostileFile{"LogNulByte", "nul.csv", "t,omega1,omega2,tau1,tau2\n0,1,1,1\0,1\n"s,
                    "identify {file} --out p.json", "nul.csv"},
        HostileFile{"GainsDuplicateKey", "dup.json", kGainsWithDuplicate, "simulate --gains {file}",
                    "key 'lambda' is given twice"},
        HostileFile{"ValidateGainsDuplicateKey", "dup.json", kGainsWithDuplicate, "validate --gains {file} --seed 3",
                    "key 'lambda' is given twice"},
        HostileFile{"BaselineDuplicateKey", "dup.json", kGainsWithDuplicate,
                    "validate --gains {gains} --seed 3 --baseline {file}", "key 'lambda' is given twice"},
        HostileFile{"NestedDuplicateKey", "dup.json",
                    R"({"lambda": [2, 2], "conditions": {"profile": "a", "profile": "b"}})", "simulate --gains {file}",
                    "key 'conditions.profile' is given twice"},
        HostileFile{"PlantDuplicateKey", "dup.json", R"({"parameters": {}, "parameters": {}})", "simulate --plant {file}",
                    "key 'parameters' is given twice"},
        HostileFile{"ScenarioSeedTwoToThe64", "seed.yaml", "record:\n  seed: 18446744073709551616\n",
                    "simulate --scenario {file}", "record.seed: must be a whole number in [0, 18446744073709551615]"},
        HostileFile{"ScenarioHugeHeading", "phi.yaml", "initial:\n  phi: 1e308\n", "simulate --scenario {file}",
                    "initial.phi: must be a finite number in [-1e4, 1e4] rad (got 1e+308)"},
        HostileFile{"ScenarioHugeWheelSpeed", "w.yaml", "initial:\n  omega: [1e9, 0]\n", "simulate --scenario {file}",
                    "initial.omega"},
        HostileFile{"ScenarioHugeDuration", "d.yaml", "simulation:\n  duration: 1e12\n", "simulate --scenario {file}",
                    "simulation.duration: must be at most 1e6 s"},
        HostileFile{"ScenarioTinyRadius", "r.yaml", "plant:\n  r: 1e-320\n", "simulate --scenario {file}", "plant.r"},
        HostileFile{"ScenarioTinyInertia", "i.yaml", "plant:\n  I_yy: 1e-310\n", "simulate --scenario {file}",
                    "plant.I_yy"},
        HostileFile{"LogZeroTorque", "zero.csv", WheelLogText([](int k) {
                      return std::to_string(2.0 * std::exp(-0.01 * k)) + "," + std::to_string(std::exp(-0.02 * k)) + ",0,0";
                    }),
                    "identify {file} --out p.json", "the torque columns tau1 and tau2 are zero throughout"},
        HostileFile{"LogConstantSpeed", "speed.csv", WheelLogText([](int k) {
                      return "2,1.5," + std::to_string(std::sin(0.05 * k)) + "," + std::to_string(std::cos(0.07 * k));
                    }),
                    "identify {file} --out p.json", "the speed columns omega1 and omega2 are constant"},
        HostileFile{"LogHugeValues", "huge.csv", WheelLogText([](int k) {
                      return std::string(k % 3 ? "1e300" : "0") + ",1," + std::to_string(std::sin(0.05 * k)) + ",1";
                    }),
                    "identify {file} --out p.json", "column 'omega1', sample 2: 1e+300 is too large"},
        HostileFile{"LogHugeTorque", "huge.csv", WheelLogText([](int k) {
                      return std::to_string(std::sin(0.03 * k)) + ",1," + (k == 7 ? "-1e200" : "1") + ",1";
                    }),
                    "identify {file} --out p.json", "column 'tau1', sample 8"}),
    [](const ::testing::TestParamInfo<HostileFile>& p) { return std::string(p.param.name); });
#endif

// asmc export, per law: the header compiles clean as C99 with gcc and clang
// (-Wall -Wextra -pedantic -Werror, double and float), uses <math.h> only,
// has no file-scope state, and the replay of a 30 s simulator run through it
// (what the controller read, its reference, the torque it commanded) agrees
// within 1e-9 N m for every switching function, noise-free and under the
// field profile's noise, delay and torque limit. The float build's largest
// difference is printed (docs/deploy.md quotes it).
class CliExportTest : public CliTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(CliExportTest, ReplayAgreesWithinOneNanoNewtonMetre) {
  const std::string law = GetParam();
  const std::string gains = Write("g.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sat", "width": 0.05})");
  const std::string field =
      " --set simulation.noise.position=0.002 --set simulation.noise.heading=0.003"
      " --set simulation.noise.wheel_speed=0.02 --set simulation.delay=true --set simulation.torque_limit=100";
  for (const char* switching : {"sign", "sat", "tanh"})
    for (const std::string& profile : {std::string(), field}) {
      const std::string out = (dir_ / (law + "_" + switching + (profile.empty() ? "" : "_field"))).string();
      const std::string what = law + ", " + switching + (profile.empty() ? "" : ", field");
      const Result r = Run("export --gains " + gains + " --set controller.type=" + law +
                           " --set controller.switching=" + switching + profile + " --out " + out + " -q");
      ASSERT_EQ(r.code, 0) << what << ": " << r.err;
      const std::string header = Slurp(out + "/asmc_controller.h");
      std::istringstream lines(header);
      for (std::string line; std::getline(lines, line);) {
        if (line.rfind("#include", 0) == 0) {
          EXPECT_EQ(line, "#include <math.h>") << what;
        }
        if (line.rfind("static ", 0) == 0) {
          EXPECT_EQ(line.rfind("static inline ", 0), 0u) << what << ": " << line;
        }
        EXPECT_EQ(line.find("malloc"), std::string::npos) << what;
      }
      EXPECT_NE(header.find("void asmc_controller_step(asmc_controller *c, double ts_in, const double meas[5],"),
                std::string::npos);
      EXPECT_NE(header.find("void asmc_controller_gain(const asmc_controller *c, double k[2])"), std::string::npos);
      EXPECT_NE(header.find("Gain file fingerprint"), std::string::npos);
      for (const char* cc : {"gcc", "clang"}) {
        const std::string build = std::string("cd ") + out + " && " + cc +
                                  " -std=c99 -Wall -Wextra -pedantic -Werror -O2 asmc_replay.c -lm -o replay_" + cc +
                                  " && " + cc +
                                  " -std=c99 -Wall -Wextra -pedantic -Werror -O2 -DASMC_REAL=float asmc_replay.c -lm "
                                  "-o replay_float_" + cc;
        const Result b = RunShell(build);
        ASSERT_EQ(b.code, 0) << what << ", " << cc << ": " << b.err << b.out;
      }
      const Result replay = RunShell("cd " + out + " && ./replay_gcc asmc_replay.csv 1e-9");
      EXPECT_EQ(replay.code, 0) << what << ": " << replay.out << replay.err;
      EXPECT_NE(replay.out.find(profile.empty() ? "30000 steps" : "29999 steps"), std::string::npos) << replay.out;
      const Result clang = RunShell("cd " + out + " && ./replay_clang asmc_replay.csv 1e-9");
      EXPECT_EQ(clang.code, 0) << what << " (clang): " << clang.out;
      // The float build agrees to a fraction of a newton metre where the
      // switching function is continuous, and not to 1e-9; with sign, a
      // step whose s lies within float rounding of 0 flips its sign.
      const Result single = RunShell("cd " + out + " && ./replay_float_gcc asmc_replay.csv 0.5");
      if (std::string(switching) != "sign") {
        EXPECT_EQ(single.code, 0) << what << " (float): " << single.out;
      }
      EXPECT_NE(RunShell("cd " + out + " && ./replay_float_gcc asmc_replay.csv 1e-9").code, 0) << what;
      std::cout << "[ export ] " << what << ": double " << replay.out << "[ export ] " << what << ": float "
                << single.out;
    }
  // A torque on the replay file that the controller did not command is caught.
  const std::string out = (dir_ / (law + "_tampered")).string();
  ASSERT_EQ(Run("export --gains " + gains + " --set controller.type=" + law + " --out " + out + " -q").code, 0);
  ASSERT_EQ(RunShell("cd " + out + " && sed -i '500s/,\\([-0-9.e]*\\)$/,1\\1/' asmc_replay.csv && gcc -std=c99 -O2 "
                     "asmc_replay.c -lm -o r")
                .code,
            0);
  EXPECT_EQ(RunShell("cd " + out + " && ./r asmc_replay.csv 1e-9").code, 1);
}

// asmc hil: the example client built on the exported header drives the
// real-time plant over UDP; the report's counts add up (every state sent
// is answered in time, late, or lost, and every step without a torque in
// time held the last one). A client that drops every tenth reply is
// counted as such and the loop still tracks: the drive holds the torque.
TEST_F(CliTest, HilCountsEveryPacketAndHoldsTheTorqueOfALostOne) {
  const std::string gains = Write("g.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sat", "width": 0.05})");
  const std::string dropper = (dir_ / "dropper.c").string();
  // The example with one line more: no answer to every tenth state.
  const Result made = RunShell("sed 's|    asmc_controller_step(&c, ts, meas, ref, tau);|"
                               "    asmc_controller_step(\\&c, ts, meas, ref, tau);\\n    if (seq % 10 == 0) continue;|' " +
                               std::string(ASMC_HIL_CLIENT_SOURCE) + " >" + dropper + " && grep -c 'seq % 10' " + dropper);
  ASSERT_EQ(made.out, "1\n") << made.err;
  for (const std::string& source : {std::string(ASMC_HIL_CLIENT_SOURCE), dropper}) {
    const std::string out = (dir_ / "hil.json").string(), md = (dir_ / "hil.md").string();
    const Result r = Run("hil --gains " + gains + " --duration 2 --rate 500 --client-source " + source + " --out " +
                         out + " --markdown " + md + " -q");
    ASSERT_EQ(r.code, 0) << source << ": " << r.err;
    const auto j = nlohmann::json::parse(Slurp(out));
    const long steps = j["steps"], sent = j["packets"]["states_sent"], on_time = j["packets"]["torques_on_time"];
    const long late = j["packets"]["torques_late"], lost = j["packets"]["lost"];
    const long held = j["packets"]["steps_holding_the_last_torque"];
    EXPECT_EQ(steps, 1000);
    EXPECT_EQ(sent, steps);
    EXPECT_EQ(on_time + held, steps);
    EXPECT_EQ(on_time + late + lost, sent);
    EXPECT_EQ(j["client"]["exit_status"], 0);
    EXPECT_FALSE(j["hil"]["diverged"].get<bool>());
    EXPECT_TRUE(std::isfinite(j["round_trip_us"]["p99"].get<double>()));
    EXPECT_LT(j["hil"]["tail_rms"].get<double>(), 0.05);
    EXPECT_NE(Slurp(md).find("| tail RMS error [m] |"), std::string::npos);
    if (source == dropper) {
      EXPECT_GE(held, 100);  // every tenth step had no answer
      EXPECT_GE(lost, 100);
    }
  }
}

// The plant server reads the wheels through the conditions' encoders and
// drives them through the delay, rate limit and lag as the simulator does:
// without noise, a session tracks as the offline run of the same conditions.
TEST_F(CliTest, HilPlantHasTheSimulatorsEncodersAndDrive) {
  const std::string gains = Write("g.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sat", "width": 0.3})");
  const std::string out = (dir_ / "hil.json").string();
  const Result r = Run("hil --gains " + gains + " --duration 3 --rate 500 --set simulation.encoder.ticks=1024 "
                       "--set simulation.encoder.bandwidth=30 --set simulation.delay=2 --set simulation.actuator.lag=0.005 "
                       "--set simulation.actuator.rate_limit=3000 --out " + out + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(out));
  const double hil = j["hil"]["tail_rms"], offline = j["offline"]["tail_rms"];
  const long held = j["packets"]["steps_holding_the_last_torque"];
  EXPECT_GT(offline, 0.0);
  // A held step (a late torque on this shared machine) moves the run: one
  // moved the tail by 3 % under a parallel test run. Encoders that read the
  // wrong wheels move it by 70 %.
  const double share = std::min(0.5, 0.02 + 0.05 * static_cast<double>(held));
  EXPECT_NEAR(hil, offline, share * offline) << held << " steps held";
}

// The real-time plant on MuJoCo (plant.engine: mujoco, 1 kHz): the session
// and its offline run are both on the contact model, the report says so,
// and the session tracks as the offline run does.
TEST_F(CliTest, HilPlantRunsOnTheMujocoEngine) {
#ifndef ASMC_WITH_MUJOCO
  GTEST_SKIP() << "built without MuJoCo";
#endif
  const std::string gains = Write("g.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sat", "width": 0.3})");
  const std::string out = (dir_ / "hil.json").string(), md = (dir_ / "hil.md").string();
  const Result r = Run("hil --gains " + gains + " --duration 3 --rate 1000 --engine mujoco --out " + out +
                       " --markdown " + md + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(out));
  EXPECT_EQ(j["plant_engine"], "mujoco");
  EXPECT_NE(Slurp(md).find("plant engine mujoco"), std::string::npos);
  EXPECT_FALSE(j["hil"]["diverged"].get<bool>());
  const double hil = j["hil"]["tail_rms"], offline = j["offline"]["tail_rms"];
  const long held = j["packets"]["steps_holding_the_last_torque"];
  EXPECT_GT(offline, 0.0);
  // A held step moves the run (HilPlantHasTheSimulatorsEncodersAndDrive);
  // MuJoCo's 37 us a period leaves less of it to a late wake-up.
  const double share = std::min(0.5, 0.1 + 0.05 * static_cast<double>(held));
  EXPECT_NEAR(hil, offline, share * offline) << held << " steps held";
  // The reduced engine's offline run of the same set differs: the report's
  // figures are MuJoCo's.
  const Result reduced = Run("hil --gains " + gains + " --duration 3 --rate 1000 --out " + out + " -q");
  ASSERT_EQ(reduced.code, 0) << reduced.err;
  const auto k = nlohmann::json::parse(Slurp(out));
  EXPECT_EQ(k["plant_engine"], "reduced");
  EXPECT_NE(k["offline"]["tail_rms"].get<double>(), offline);
}

// Faults in the loop (faults.*): the counts of each injected fault agree
// with its rate (within 5 standard deviations of the binomial), a frozen
// or stuck window counts its steps, and the loop still tracks under 10 %
// loss with the drive holding. A controller that stops answering, with
// the drive's timeout, stops the robot: zero torque, and the wheels at
// rest at the end. A jitter of a period or a rate outside [0, 1] is one line.
TEST_F(CliTest, HilFaultsAreCountedAndATimeoutStopsTheRobot) {
  const std::string gains = Write("g.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sat", "width": 0.3})");
  const std::string out = (dir_ / "hil.json").string(), md = (dir_ / "hil.md").string();
  const Result r = Run("hil --gains " + gains + " --duration 4 --rate 500 --set faults.loss=0.1 --set faults.stale=0.05"
                       " --set faults.jitter=0.0005 --set faults.freeze_at=1 --set faults.freeze_for=0.1"
                       " --set faults.stick_at=2 --set faults.stick_for=0.2 --out " + out + " --markdown " + md + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(out));
  const auto& c = j["faults"]["counts"];
  const double n = j["steps"].get<double>();
  ASSERT_EQ(n, 2000.0);
  auto binomial = [&](const char* key, double trials, double p) {
    const double mean = trials * p, sd = std::sqrt(trials * p * (1.0 - p));
    EXPECT_NEAR(c[key].get<double>(), mean, 5.0 * sd) << key << ": " << c.dump() << j["packets"].dump();
  };
  binomial("states_dropped", n, 0.1);
  // A torque can only be dropped when its state got through and it came in time.
  binomial("torques_dropped", n - c["states_dropped"].get<double>() - j["packets"]["torques_late"].get<double>(), 0.1);
  binomial("stale_states", n - c["frozen_states"].get<double>(), 0.05);
  EXPECT_EQ(c["frozen_states"].get<long>(), 50);        // 0.1 s at 500 Hz
  EXPECT_EQ(c["stuck_encoder_steps"].get<long>(), 100);  // 0.2 s
  EXPECT_EQ(c["jittered_states"].get<long>(), 2000);
  EXPECT_GT(c["jitter_mean_us"].get<double>(), 150.0);  // uniform on [0, 500] us: a mean of 250
  EXPECT_LT(c["jitter_mean_us"].get<double>(), 350.0);
  EXPECT_LE(c["jitter_max_us"].get<double>(), 500.0);
  EXPECT_FALSE(j["hil"]["diverged"].get<bool>());
  // The injected faults keep the tracking within twice the offline error.
  // Torques that a loaded machine delivers late are faults of its own, not
  // injected: with more than 2 % of them the bound is not this test's.
  const double late = j["packets"]["torques_late"].get<double>() / n;
  if (late < 0.02)
    EXPECT_LT(j["hil"]["max_error"].get<double>(), 2.0 * j["offline"]["max_error"].get<double>())
        << j["packets"].dump() << j["hil"].dump();
  else
    std::cout << "[ hil ] " << 100.0 * late << " % of torques came late on this machine's load: the bound on the "
              << "tracking error is not checked\n";
  EXPECT_NE(Slurp(md).find("| states_dropped |"), std::string::npos);
  // The controller stops at 1 s; with the drive's 50 ms timeout the wheels
  // get zero torque and coast to rest against their friction within the
  // 4 s left (1 N m of Coulomb friction a wheel on the 198 kg platform).
  const Result stop = Run("hil --gains " + gains + " --duration 5 --rate 500 --set faults.controller_stop=1"
                          " --set faults.timeout=0.05 --out " + out + " -q");
  ASSERT_EQ(stop.code, 0) << stop.err;
  const auto k = nlohmann::json::parse(Slurp(out));
  // Every torque of the 4 s after the stop (2000 at 500 Hz) is ignored: it
  // came in time and is counted, or came late (a loaded machine's, counted
  // as late); none of them is applied.
  EXPECT_GE(k["faults"]["counts"]["torques_after_controller_stop"].get<long>() +
                k["packets"]["torques_late"].get<long>(),
            1900)
      << k["packets"].dump();
  EXPECT_LE(k["packets"]["torques_on_time"].get<long>(), 500) << "a torque after the stop was applied";
  EXPECT_GE(k["faults"]["counts"]["steps_after_timeout"].get<long>(), 2000 - 25 - 25);
  for (int i = 0; i < 2; ++i) EXPECT_LT(std::abs(k["final_wheel_speeds_rad_s"][i].get<double>()), 0.01) << i;
  // Holding instead, the wheels keep turning after the controller stopped.
  const Result hold = Run("hil --gains " + gains + " --duration 5 --rate 500 --set faults.controller_stop=1 --out " +
                          out + " -q");
  ASSERT_EQ(hold.code, 0) << hold.err;
  const auto h = nlohmann::json::parse(Slurp(out));
  EXPECT_GT(std::abs(h["final_wheel_speeds_rad_s"][0].get<double>()) +
                std::abs(h["final_wheel_speeds_rad_s"][1].get<double>()),
            0.5);
  // Bad faults: one line, exit 2, nothing written.
  fs::remove(out);
  for (const std::string& bad : {std::string("faults.loss=1.5"), std::string("faults.jitter=0.002"),
                                 std::string("faults.on_miss=coast")}) {
    const Result b = Run("hil --gains " + gains + " --rate 500 --duration 1 --set " + bad + " --out " + out);
    EXPECT_EQ(b.code, 2) << bad << ": " << b.err;
    EXPECT_NE(b.err.find(bad.substr(0, bad.find('='))), std::string::npos) << b.err;
    EXPECT_EQ(std::count(b.err.begin(), b.err.end(), '\n'), 1) << b.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

// SIGINT during a HIL session: exit 130, no report, the client told to
// stop, and no scratch folder left.
TEST_F(CliTest, HilStoppedBySigintWritesNothingAndLeavesNothing) {
  const std::string gains = Write("g.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sat", "width": 0.05})");
  const std::string out = (dir_ / "hil.json").string(), tmp = (dir_ / "tmp").string();
  fs::create_directories(tmp);
  // Stopped once the session has shown progress (a state, not a time).
  const std::string base = (dir_ / "hil").string();
  const char* before = std::getenv("TMPDIR");
  const std::string was = before ? before : "";
  ::setenv("TMPDIR", tmp.c_str(), 1);
  const int status = TerminateWhen("hil --gains " + gains + " --duration 20 --out " + out, base,
                                   [&](int) { return Slurp(base + ".err").find("hil: ") != std::string::npos; }, SIGINT);
  if (was.empty()) ::unsetenv("TMPDIR");
  else ::setenv("TMPDIR", was.c_str(), 1);
  EXPECT_EQ(status, 130) << Slurp(base + ".err");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::is_empty(tmp)) << "a scratch folder is left in " << tmp;
  const std::string said = Slurp(base + ".out");
  EXPECT_NE(said.find("states answered"), std::string::npos) << "the client was not told to stop: " << said;
}

// Under the second field profile (encoders, a delay of two samples, a drive
// with a rate limit and a lag) the replay still proves the export: the
// controller's command, which the drive then shapes, within 1e-9 N m.
TEST_F(CliTest, ExportReplayHoldsUnderEncodersAndALaggingDrive) {
  const std::string gains = Write("g.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "sat", "width": 0.3})");
  for (const char* law : {"asmc-filtered", "adaptive-super-twisting"}) {
    const std::string out = (dir_ / law).string();
    const Result r = Run("export --gains " + gains + " --set controller.type=" + law +
                         " --set simulation.noise.position=0.002 --set simulation.encoder.ticks=4096"
                         " --set simulation.encoder.bandwidth=40 --set simulation.delay=2"
                         " --set simulation.actuator.lag=0.004 --set simulation.actuator.rate_limit=5000"
                         " --set simulation.torque_limit=100 --out " + out + " -q");
    ASSERT_EQ(r.code, 0) << law << ": " << r.err;
    const Result replay =
        RunShell("cd " + out + " && gcc -std=c99 -O2 asmc_replay.c -lm -o replay && ./replay asmc_replay.csv 1e-9");
    EXPECT_EQ(replay.code, 0) << law << ": " << replay.out << replay.err;
    EXPECT_NE(replay.out.find("29998 steps"), std::string::npos) << replay.out;  // two rows undone by the delay
  }
}

// A set tuned with encoders exports their speed estimate: from the counts
// alone, asmc_controller_step_counts commands what the simulator's
// controller did (double within 1e-9 N m, float within a fraction of a
// newton metre), with the filter and without it (bandwidth 0: the raw
// difference), and with speed noise in the conditions (which the counts'
// replay leaves out). A set without encoders has no counts step and says
// so.
TEST_F(CliTest, ExportWithEncodersCarriesTheSpeedEstimate) {
  const std::string gains = Write("g.json", R"({"controller_type": "adaptive-super-twisting", "lambda": [3, 3],
    "alpha_min": [5, 5], "alpha_max": [15, 15], "alpha_init": [10, 10], "alpha_rate": [1, 1],
    "ast_threshold": [0.02, 0.02], "beta_ratio": [4, 4], "switching": "sat", "width": 0.1})");
  const std::string field = " --set simulation.noise.position=0.002 --set simulation.noise.heading=0.003"
                            " --set simulation.delay=1 --set simulation.torque_limit=100";
  int cell = 0;
  for (const std::string& encoder : {std::string(" --set simulation.encoder.bandwidth=40"),
                                     std::string(" --set simulation.encoder.bandwidth=0"),
                                     std::string(" --set simulation.encoder.bandwidth=40 --set "
                                                 "simulation.noise.wheel_speed=0.02")}) {
    const std::string out = (dir_ / ("enc" + std::to_string(cell++))).string();
    const Result r = Run("export --gains " + gains + field + " --set simulation.encoder.ticks=2048" + encoder +
                         " --out " + out);
    ASSERT_EQ(r.code, 0) << encoder << ": " << r.err;
    EXPECT_NE(r.out.find("asmc_controller_step_counts"), std::string::npos) << r.out;
    const std::string header = Slurp(out + "/asmc_controller.h");
    EXPECT_NE(header.find("static inline void asmc_controller_step_counts(asmc_controller *c, double ts_in, "
                          "const double pose[3],"),
              std::string::npos);
    EXPECT_NE(header.find("#define ASMC_ENC_TICKS 2048"), std::string::npos);
    const std::string csv = Slurp(out + "/asmc_replay_counts.csv");
    ASSERT_EQ(csv.rfind("t,ts,x,y,phi,count1,count2,", 0), 0u) << csv.substr(0, 80);
    const Result build = RunShell("cd " + out +
                                  " && gcc -std=c99 -Wall -Wextra -pedantic -Werror -O2 asmc_replay.c -lm -o replay"
                                  " && gcc -std=c99 -Wall -Wextra -pedantic -Werror -O2 -DASMC_REAL=float "
                                  "asmc_replay.c -lm -o replay_float");
    ASSERT_EQ(build.code, 0) << build.err << build.out;
    const Result counts = RunShell("cd " + out + " && ./replay asmc_replay_counts.csv 1e-9");
    EXPECT_EQ(counts.code, 0) << encoder << ": " << counts.out << counts.err;
    EXPECT_NE(counts.out.find("29999 steps"), std::string::npos) << counts.out;
    const Result single = RunShell("cd " + out + " && ./replay_float asmc_replay_counts.csv 0.5");
    EXPECT_EQ(single.code, 0) << encoder << " (float): " << single.out;
    EXPECT_EQ(RunShell("cd " + out + " && ./replay asmc_replay.csv 1e-9").code, 0) << "the speed step still replays";
    std::cout << "[ export counts ]" << encoder << ": double " << counts.out << "[ export counts ]" << encoder
              << ": float " << single.out;
  }
  // The counts' replay is the counts: a tick more on one row is caught.
  const std::string out = (dir_ / "enc0").string();
  ASSERT_EQ(RunShell("cd " + out + " && awk -F, -v OFS=, 'NR == 500 { $6 = $6 + 1 } { print }' "
                     "asmc_replay_counts.csv > tampered.csv && ./replay tampered.csv 1e-9").code,
            1);
  // Without encoders: no counts step, no counts replay, and it says so.
  const std::string plain = (dir_ / "plain").string();
  const Result r = Run("export --gains " + gains + field + " --out " + plain);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("encoders: none"), std::string::npos) << r.out;
  EXPECT_EQ(Slurp(plain + "/asmc_controller.h").find("asmc_controller_step_counts("), std::string::npos);
  EXPECT_FALSE(fs::exists(plain + "/asmc_replay_counts.csv"));
  // A counts file given to a controller without encoders is a bad file.
  ASSERT_EQ(RunShell("cd " + plain + " && gcc -std=c99 -O2 asmc_replay.c -lm -o replay").code, 0);
  EXPECT_EQ(RunShell("cd " + plain + " && ./replay " + out + "/asmc_replay_counts.csv 1e-9").code, 2);
}

// asmc pil: the exported controller built for a Cortex-M4F and replayed on
// QEMU's MPS2-AN386 board. In double (software floating point) it is the
// simulator's to 1e-9 N m, in float (the FPU) within a fraction of a newton
// metre; the SysTick calibration counts the 200000-instruction loop at
// QEMU's 40 instructions a tick (-icount shift=0, a 25 MHz clock), and a
// step costs hundreds of instructions in float and several times more in
// software double. With encoders the counts' step replays too. Without the
// cross compiler the command says which package to install.
TEST_F(CliTest, PilReplaysTheControllerOnACortexM4F) {
  const std::string gains = std::string(ASMC_SOURCE_DIR) + "/results/controllers/infinity.gains.json";
  double instructions[2] = {0.0, 0.0};
  int k = 0;
  for (const char* real : {"double", "float"}) {
    const std::string out = (dir_ / (std::string("pil_") + real + ".json")).string();
    const Result r = Run("pil --gains " + gains + " --real " + real + " --replay-duration 2 --out " + out);
    ASSERT_EQ(r.code, 0) << real << ": " << r.err << r.out;
    const auto j = nlohmann::json::parse(Slurp(out));
    EXPECT_EQ(j["calibration"]["ticks"].get<double>(), 5000.0) << "40 instructions a tick";
    for (const char* replay : {"replay", "counts_replay"}) {
      ASSERT_TRUE(j.contains(replay)) << replay << ": the field set reads encoders";
      const auto& x = j[replay];
      EXPECT_EQ(x["steps"].get<long>(), 1999) << replay;  // 2 s at 1 ms, one row undone by the delay
      EXPECT_LE(x["largest_torque_difference_nm"].get<double>(), std::string(real) == "double" ? 1e-9 : 0.5)
          << real << " " << replay;
      EXPECT_GT(x["instructions_per_step"].get<double>(), 100.0) << replay;
    }
    EXPECT_GT(j["code_size_bytes"]["controller"].get<double>(), 200.0);
    EXPECT_LT(j["code_size_bytes"]["controller"].get<double>(), j["code_size_bytes"]["program"].get<double>());
    instructions[k++] = j["replay"]["instructions_per_step"].get<double>();
    std::cout << "[ pil ] " << real << ": " << r.out;
  }
  EXPECT_GT(instructions[0], 3.0 * instructions[1]) << "double in software costs more than float on the FPU";
  // A tolerance the float build does not meet is exit 1, with the report.
  const std::string tight = (dir_ / "pil_tight.json").string();
  const Result t = Run("pil --gains " + gains + " --real float --replay-duration 0.5 --tolerance 1e-12 --out " + tight);
  EXPECT_EQ(t.code, 1) << t.out << t.err;
  EXPECT_NE(t.out.find("BEYOND"), std::string::npos) << t.out;
  EXPECT_FALSE(nlohmann::json::parse(Slurp(tight))["passed"].get<bool>());
  // No cross compiler on the PATH: one line naming the package, exit 2.
  const Result missing = RunShell("PATH=" + dir_.string() + " " + std::string(ASMC_BINARY) + " pil --gains " + gains);
  EXPECT_EQ(missing.code, 2) << missing.err;
  EXPECT_NE(missing.err.find("install gcc-arm-none-eabi"), std::string::npos) << missing.err;
}

/// Every law name of the registry: a new law exports, or this test fails.
std::vector<const char*> EveryLawName() {
  std::vector<const char*> out;
  asmc::Laws::ForEach([&out](const auto* tag) {
    for (const char* n : std::remove_pointer_t<decltype(tag)>::kNames) out.push_back(n);
  });
  return out;
}

INSTANTIATE_TEST_SUITE_P(Laws, CliExportTest, ::testing::ValuesIn(EveryLawName()),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           std::string n = p.param;
                           n.erase(std::remove(n.begin(), n.end(), '-'), n.end());
                           return n;
                         });

#if defined(ASMC_WITH_TUNING) && defined(ASMC_WITH_IDENTIFICATION)
/// The asmc command lines of the README's shell blocks (continuations
/// joined), in order.
std::vector<std::string> ReadmeExamples(const std::string& readme) {
  std::vector<std::string> lines;
  std::istringstream in(readme);
  bool in_sh = false;
  std::string joined;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) {
      in_sh = !in_sh && line == "```sh";
      continue;
    }
    if (!in_sh) continue;
    if (joined.empty() && line.rfind("build/release/cli/asmc ", 0) != 0) continue;
    const bool more = !line.empty() && line.back() == '\\';
    joined += more ? line.substr(0, line.size() - 1) : line;
    if (!more) {
      lines.push_back(joined);
      joined.clear();
    }
  }
  return lines;
}

/// `line` with the value of `flag` set to `value` (added when absent).
std::string WithFlag(std::string line, const std::string& flag, const std::string& value) {
  const std::size_t at = line.find(" " + flag + " ");
  if (at == std::string::npos) {
    const std::size_t comment = line.find("  #");
    const std::string add = " " + flag + " " + value;
    return comment == std::string::npos ? line + add : line.insert(comment, add);
  }
  const std::size_t begin = at + flag.size() + 2, end = line.find(' ', begin);
  return line.replace(begin, end == std::string::npos ? std::string::npos : end - begin, value);
}

// Every asmc example of the README runs and exits 0, in the README's order,
// in a folder of its own with the repository's data and scenarios; long
// jobs at a reduced budget (a few evaluations, a few members). An example
// that needs a file a later one writes (simulate --gains before the tune
// that writes gains.json) runs again after the rest.
TEST_F(CliTest, EveryReadmeExampleRuns) {
  const std::vector<std::string> examples = ReadmeExamples(Slurp(std::string(ASMC_SOURCE_DIR) + "/README.md"));
  ASSERT_GE(examples.size(), 15u);
  fs::create_directory_symlink(fs::path(ASMC_SOURCE_DIR) / "data", dir_ / "data");
  fs::create_directory_symlink(fs::path(ASMC_SOURCE_DIR) / "scenarios", dir_ / "scenarios");
  auto reduced = [](std::string line) {
    line.replace(0, std::string("build/release/cli/asmc").size(), ASMC_BINARY);
    const std::string command = line.substr(line.find("asmc ") + 5, line.find(' ', line.find("asmc ") + 5) -
                                                                     line.find("asmc ") - 5);
    if (command == "tune") {
      line = WithFlag(WithFlag(line, "--budget", "4"), "--ensemble", "2");
      if (line.find("--pareto ") != std::string::npos) line = WithFlag(line, "--pareto-points", "3");
      if (line.find("--adversarial ") != std::string::npos) line = WithFlag(line, "--adversarial", "1");
      line = WithFlag(line, "--set", "simulation.duration=4");
    } else if (command == "validate") {
      line = WithFlag(WithFlag(line, "--ensemble", "3"), "--long-members", "1");
    } else if (command == "hil") {
      line = WithFlag(line, "--duration", "1");
    } else if (command == "pil") {
      line = WithFlag(line, "--replay-duration", "0.5");
    } else if (command == "stress") {
      line = WithFlag(WithFlag(line, "--budget", "4"), "--sampled", "3");
    } else if (command == "adaptation-map") {
      line = WithFlag(WithFlag(WithFlag(line, "--ensemble", "2"), "--events", "0,1"), "--noise", "1");
    }
    return line;
  };
  std::vector<std::string> deferred;
  for (const std::string& example : examples) {
#ifndef ASMC_WITH_MUJOCO
    if (example.find("--engine mujoco") != std::string::npos) continue;  // refused in a build without MuJoCo
#endif
    const std::string line = reduced(example);
    const Result r = RunShell("cd " + dir_.string() + " && bash -c '" + line + "' </dev/null");
    if (r.code == 2 && (r.err.find("No such file") != std::string::npos ||
                        r.err.find("no such scenario file") != std::string::npos)) {
      deferred.push_back(line);
      continue;
    }
    EXPECT_EQ(r.code, 0) << example << "\nran as: " << line << "\n" << r.err;
  }
  for (const std::string& line : deferred) {
    const Result r = RunShell("cd " + dir_.string() + " && bash -c '" + line + "' </dev/null");
    EXPECT_EQ(r.code, 0) << line << "\n" << r.err;
  }
  EXPECT_LE(deferred.size(), 3u);
}
#endif

class CliIdentifyBadInputTest : public CliTest, public ::testing::WithParamInterface<BadInput> {};

TEST_P(CliIdentifyBadInputTest, OneLineNonZeroExitNothingWritten) {
  const BadInput& c = GetParam();
  const std::string log = Write("log.csv", c.yaml);
  const Result r = Run("identify " + log + " --out " + (dir_ / "p.json").string() + " --plot " +
                       (dir_ / "figs").string() + " " + c.args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
  EXPECT_TRUE(Outputs({log}).empty()) << Outputs({log}).front();
}

std::string ConstantLog() {
  std::string s = "t,omega1,omega2,tau1,tau2\n";
  for (int k = 0; k < 200; ++k) s += std::to_string(0.01 * k) + ",3,2,2.5,2.4\n";
  return s;
}

const std::string kConstant = ConstantLog();

/// Speeds that ramp at a constant rate: the inertia's regressor (the
/// acceleration) is a constant, as the Coulomb level's is, so the fit
/// cannot tell them apart whatever the torque does.
std::string RampLog() {
  std::string s = "t,omega1,omega2,tau1,tau2\n";
  for (int k = 0; k < 400; ++k) {
    const double t = 0.01 * k;
    s += std::to_string(t) + "," + std::to_string(1 + 0.5 * t) + "," + std::to_string(2 + 0.25 * t) + "," +
         std::to_string(std::sin(3 * t)) + "," + std::to_string(std::cos(2 * t)) + "\n";
  }
  return s;
}

const std::string kRamp = RampLog();

INSTANTIATE_TEST_SUITE_P(
    Inputs, CliIdentifyBadInputTest,
    ::testing::Values(
        BadInput{"MissingColumns", "time,curL,curR,velL,velR\n0,1,1,0.1,0.1\n", "",
                 "missing columns t, omega1 (or theta1), tau1, omega2 (or theta2), tau2 (found: time, curL, "
                 "curR, velL, velR"},
        BadInput{
            "MapToAbsentColumn", "time,curL,curR,velL,velR\n0,1,1,0.1,0.1\n", "--columns t=time,tau1=curX",
            "the column map tau1=curX names no column of the file (found: time, curL, curR, velL, velR)"},
        BadInput{"TimeNotIncreasing", "t,omega1,omega2,tau1,tau2\n0,1,1,1,1\n0.1,1,1,1,1\n0.1,1,1,1,1\n", "",
                 "line 4: time does not increase"},
        BadInput{"NaNRow", "t,omega1,omega2,tau1,tau2\n0,1,1,1,1\n0.1,nan,1,1,1\n", "",
                 "line 3, column 'omega1': NaN"},
        BadInput{"DuplicateColumn", "t,omega1,omega2,tau1,tau2,omega1\n0,1,1,1,1,1\n", "",
                 "line 1: column 'omega1' appears twice in the header"},
        BadInput{"FixedAndFree", kConstant.c_str(), "--fix F_v1=1 --free F_v1",
                 "--free F_v1: also given to --fix; a parameter is either fixed or free"},
        BadInput{"EmptyRow", "t,omega1,omega2,tau1,tau2\n0,1,1,1,1\n,,,,\n", "",
                 "line 3, column 't': not a number"},
        BadInput{"FewerSamplesThanParameters",
                 "t,omega1,omega2,tau1,tau2\n0,1,1,1,1\n0.1,1,2,1,2\n0.2,2,2,2,2\n",
                 "--window 3 --order 1 --holdout 0", "samples to fit, not more than the 6 free parameters"},
        BadInput{"ConstantTorqueAndSpeed", kConstant.c_str(), "--holdout 0",
                 "the speed columns omega1 and omega2 are constant throughout"},
        BadInput{"RampedSpeeds", kRamp.c_str(), "--holdout 0",
                 "the input does not excite every parameter: "},
        BadInput{"UnknownMethod", kConstant.c_str(), "--method lsq",
                 "--method: must be one of ee, oe, both, pe, equation-error, output-error, equation-error+output-error, "
                 "prediction-error, equation-error+prediction-error (got 'lsq')"},
        BadInput{"UnknownSpeedUnit", kConstant.c_str(), "--speed-unit km/h",
                 "--speed-unit: must be one of rad/s, m/s (got 'km/h')"},
        BadInput{"UnknownLoss", kConstant.c_str(), "--loss tukey:1",
                 "--loss: must be one of none, huber, cauchy (got 'tukey')"},
        BadInput{"HoldoutWithHeldOutFiles", kConstant.c_str(), "--holdout 0.3 --validate-on other.csv",
                 "--holdout: cannot be used with held-out files (--validate-on or validate_on)"},
        BadInput{"SegmentBelowTenSamples", kConstant.c_str(), "--holdout 0 --method oe --segment 0.05",
                 "the output-error segment of 0.05 s is 5 samples at dt 0.01 s; a shooting segment needs at "
                 "least 10 samples (--segment or segment_length 0.1 s or more)"},
        BadInput{"BadHorizon", kConstant.c_str(), "--holdout 0 --horizons 1,2.5",
                 "--horizons: '2.5' is not a horizon: give whole samples (1,3,10) or seconds (0.5s,1.5s)"},
        BadInput{"ZeroRestart", kConstant.c_str(), "--restart-every 0",
                 "--restart-every: must be a number in (0, 100000] (got '0')"},
        BadInput{"UnknownSpread", kConstant.c_str(), "--spread bootstrap",
                 "--spread: must be one of logs, none (got 'bootstrap')"},
        BadInput{"ZeroCoulombWidth", kConstant.c_str(), "--coulomb-width 0",
                 "--coulomb-width: must be a number in (0, 1000] (got '0')"}),
    [](const ::testing::TestParamInfo<BadInput>& p) { return std::string(p.param.name); });
#endif

}  // namespace
