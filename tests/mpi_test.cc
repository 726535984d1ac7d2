// asmc under mpirun (docs/cluster.md): the members of each evaluation are
// dealt out to the ranks, and every result is bit-identical to one process
// for any number of ranks and threads; a rank that dies or hangs ends the
// job with one line and an intact checkpoint, and a resume on another
// number of ranks reaches the uninterrupted result. Open MPI over loopback.

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "tests/cli_fixture.h"

namespace {

class MpiTest : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    // Open MPI refuses root unless told; these tests may run as root.
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    ::unsetenv("ASMC_RANK_TIMEOUT");
  }

  /// asmc on `ranks` ranks, oversubscribing this machine's cores; `quiet`
  /// passes mpirun's -q, which leaves out Open MPI's own notes.
  static std::string Mpi(int ranks, const std::string& args, bool quiet = false) {
    return std::string(ASMC_MPIEXEC) + (quiet ? " -q" : "") + " --oversubscribe -np " + std::to_string(ranks) + " " +
           ASMC_BINARY + " " + args;
  }

  /// Starts `command` in the background, waits until `file` exists (and,
  /// with `holding`, holds that text), then sends `sig` to the process of
  /// MPI rank `rank`, trying again until that process is there; returns
  /// the job's exit status and stderr.
  Result SignalRankWhen(const std::string& command, const std::string& file, int rank, int sig,
                        const std::string& holding = "") {
    const std::string err = (dir_ / "job.err").string(), code = (dir_ / "job.code").string();
    const std::string launch = "sh -c '" + command + " >/dev/null 2>" + err + "; echo $? >" + code + "' &";
    EXPECT_EQ(std::system(launch.c_str()), 0);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    auto ready = [&] {
      return fs::exists(file) && (holding.empty() || Slurp(file).find(holding) != std::string::npos);
    };
    while (!ready() && std::chrono::steady_clock::now() < deadline && !(fs::exists(code) && !Slurp(code).empty()))
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_TRUE(ready()) << "the job never wrote " << file << (holding.empty() ? "" : " with '" + holding + "'");
    // The ranks are asmc processes whose environment names their rank.
    const std::string find = "for p in $(pgrep -x asmc); do tr '\\0' '\\n' </proc/$p/environ 2>/dev/null | "
                             "grep -qx OMPI_COMM_WORLD_RANK=" + std::to_string(rank) +
                             " && grep -qs " + dir_.filename().string() + " /proc/$p/cmdline && kill -" +
                             std::to_string(sig) + " $p && echo $p; done";
    Result found = RunShell(find);
    while (found.out.empty() && std::chrono::steady_clock::now() < deadline &&
           !(fs::exists(code) && !Slurp(code).empty())) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      found = RunShell(find);
    }
    EXPECT_FALSE(found.out.empty()) << "no process of rank " << rank;
    while (!fs::exists(code) || Slurp(code).empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return {std::atoi(Slurp(code).c_str()), "", Slurp(err)};
  }
};

/// The lines of `err` that asmc wrote (they start "asmc:").
long AsmcLines(const std::string& err) {
  std::istringstream in(err);
  long n = 0;
  for (std::string line; std::getline(in, line);) n += line.rfind("asmc:", 0) == 0;
  return n;
}

/// The JSON of a file without the keys that time the run or record its
/// thread count.
nlohmann::json Untimed(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  std::function<void(nlohmann::json&)> strip = [&](nlohmann::json& v) {
    if (v.is_object()) {
      for (const char* k :
           {"wall_time_s", "evaluations_per_second", "simulated_steps_per_second", "elapsed_s", "threads"})
        v.erase(k);
      for (auto& [key, child] : v.items()) strip(child);
    } else if (v.is_array()) {
      for (auto& child : v) strip(child);
    }
  };
  strip(j);
  return j;
}

/// A short field-like config: noise, delay, a torque limit and drawn
/// control periods, so that members differ in their step counts.
constexpr const char* kField = R"(scenario:
  simulation: {duration: 3, noise: {position: 0.001, wheel_speed: 0.01}, delay: true, torque_limit: 150}
  ensemble: {control_period: [0.001, 0.004], m_c: [75.2, 188]}
long_horizon: {duration: 5, members: 3}
search: {budget: 16}
ensemble: {size: 7}
)";

TEST_F(MpiTest, ValidateIsBitIdenticalOnOneTwoAndThreeRanksAndAnyThreads) {
  const std::string cfg = Write("field.yaml", kField), g = (dir_ / "g.json").string();
  ASSERT_EQ(Run("tune --config " + cfg + " --seed 3 --quiet --out " + g).code, 0);
  const std::string common = "validate --gains " + g + " --seed 9 --ensemble 11 --baseline scenario --quiet";
  const std::string one = (dir_ / "one.json").string();
  const Result r = Run(common + " --threads 1 --out " + one + " --markdown " + (dir_ / "one.md").string());
  ASSERT_EQ(r.code, 0) << r.err;
  int compared = 0;
  for (const auto& [ranks, threads] : std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {3, 1}, {2, 2}, {3, 0}}) {
    const std::string tag = std::to_string(ranks) + "x" + std::to_string(threads);
    const std::string out = (dir_ / ("v" + tag + ".json")).string(), md = (dir_ / ("v" + tag + ".md")).string();
    const Result m = RunShell(Mpi(ranks, common + " --threads " + std::to_string(threads) + " --out " + out +
                                             " --markdown " + md));
    ASSERT_EQ(m.code, 0) << tag << ": " << m.err;
    EXPECT_EQ(Slurp(out), Slurp(one)) << tag;
    EXPECT_EQ(Slurp(md), Slurp((dir_ / "one.md").string())) << tag;
    ++compared;
  }
  EXPECT_EQ(compared, 5);
  // The report scores both sets on all 11 members, and they differ: the
  // comparison above is of two real evaluations, not of empty reports.
  const auto j = nlohmann::json::parse(Slurp(one));
  EXPECT_EQ(j["gains"]["members"], 11);
  ASSERT_EQ(j["baselines"].size(), 1u);
  EXPECT_NE(j["gains"]["objective"]["value"], j["baselines"][0]["objective"]["value"]);
  EXPECT_GT(j["gains"]["objective"]["member_cost"]["worst"].get<double>(),
            j["gains"]["objective"]["member_cost"]["median"].get<double>());
}

TEST_F(MpiTest, ShortTuneAndStressAreBitIdenticalAcrossRanks) {
  const std::string cfg = Write("field.yaml", kField);
  const std::string one = (dir_ / "one.json").string(), two = (dir_ / "two.json").string(),
                    three = (dir_ / "three.json").string();
  const std::string tune = "tune --config " + cfg + " --seed 4 --quiet --out ";
  ASSERT_EQ(Run(tune + one).code, 0);
  Result m = RunShell(Mpi(2, tune + two));
  ASSERT_EQ(m.code, 0) << m.err;
  m = RunShell(Mpi(3, tune + three + " --threads 2"));
  ASSERT_EQ(m.code, 0) << m.err;
  const auto a = Untimed(Slurp(one));
  EXPECT_EQ(Untimed(Slurp(two)), a);
  EXPECT_EQ(Untimed(Slurp(three)), a);
  EXPECT_EQ(Slurp(dir_ / "two.trace.csv").empty(), false);

  const std::string stress = "stress --gains " + one + " --budget 12 --sampled 9 --quiet --out ";
  const std::string s1 = (dir_ / "s1.json").string(), s3 = (dir_ / "s3.json").string();
  ASSERT_EQ(Run(stress + s1).code, 0);
  m = RunShell(Mpi(3, stress + s3));
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(Untimed(Slurp(s3)), Untimed(Slurp(s1)));
}

// Rank 0 deals each evaluation in pieces, as ranks free up: every rank
// runs some, every member runs once, and the other ranks get more than one
// piece each. A tuning job sends its members whole once; after that a
// piece names indices into them, a few hundred bytes.
TEST_F(MpiTest, MembersAreDealtInPiecesToEveryRankEachOnce) {
  const std::string cfg = Write("field.yaml", kField), g = (dir_ / "g.json").string();
  const std::string stats = (dir_ / "stats.json").string(), tune_stats = (dir_ / "tune-stats.json").string();
  Result m = RunShell("ASMC_MPI_STATS=" + tune_stats + " " + Mpi(2, "tune --config " + cfg + " --seed 3 --quiet --out " + g));
  ASSERT_EQ(m.code, 0) << m.err;
  const auto t = nlohmann::json::parse(Slurp(tune_stats));
  EXPECT_EQ(t["ranks"], 2);
  EXPECT_GT(t["ensemble_bytes"].get<long>(), 7 * 100);  // 7 members, sent whole once
  EXPECT_LT(t["request_bytes_per_piece"].get<long>(), 2000);  // then a scenario and indices
  EXPECT_GT(t["reply_bytes_per_member"].get<double>(), 100.0);
  EXPECT_LT(t["reply_bytes_per_member"].get<double>(), 1000.0);

  // 30 s runs: with the 3 s of the tuning, the 400 members took about 20 ms
  // of arithmetic, and rank 0's own thread could take every piece after the
  // first two before the other ranks, on a loaded machine, answered theirs.
  m = RunShell("ASMC_MPI_STATS=" + stats + " " +
               Mpi(3, "validate --gains " + g +
                          " --set simulation.duration=30 --seed 9 --ensemble 400 --long-horizon 0 --threads 1 "
                          "--quiet --out " +
                          (dir_ / "v.json").string()));
  ASSERT_EQ(m.code, 0) << m.err;
  const auto v = nlohmann::json::parse(Slurp(stats));
  const int evaluations = v["evaluations"].get<int>();
  ASSERT_GE(evaluations, 1);
  double members = 0.0;
  ASSERT_EQ(v["rank_members"].size(), 3u);
  for (const auto& n : v["rank_members"]) {
    EXPECT_GT(n.get<double>(), 0.0);
    members += n.get<double>();
  }
  EXPECT_EQ(members, 400.0 * evaluations);
  EXPECT_GE(v["pieces_sent"].get<int>(), 3 * evaluations);  // more than one piece per other rank
  EXPECT_EQ(v["ensemble_bytes"], 0);  // each member met once: it travels with its piece
}

TEST_F(MpiTest, MoreRanksThanMembersStillAgree) {
  const std::string one = (dir_ / "one.json").string(), four = (dir_ / "four.json").string();
  const std::string common = "tune --set simulation.duration=3 --budget 6 --ensemble 2 --seed 2 --quiet --out ";
  ASSERT_EQ(Run(common + one).code, 0);
  const Result m = RunShell(Mpi(3, common + four));
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(Untimed(Slurp(four)), Untimed(Slurp(one)));
}

// A killed rank: mpirun ends the job; rank 0 says what it was doing, removes
// its temporaries, and the checkpoint it leaves resumes, on another number
// of ranks, to the result of a run that was never interrupted.
TEST_F(MpiTest, KilledRankEndsTheJobAndTheCheckpointResumesOnOtherRanks) {
  const std::string run = "tune --set simulation.duration=40 --budget 150 --ensemble 4 --seed 6 --quiet";
  const std::string whole = (dir_ / "whole.json").string(), g = (dir_ / "g.json").string(),
                    ck = (dir_ / "ck.json").string();
  ASSERT_EQ(Run(run + " --out " + whole).code, 0);
  const Result killed =
      SignalRankWhen(Mpi(2, run + " --out " + g + " --checkpoint " + ck + " --checkpoint-every 0"), ck, 1, SIGKILL);
  EXPECT_NE(killed.code, 0);
  EXPECT_NE(killed.err.find("asmc: error: MPI rank 1 of 2 died or hangs: no answer to evaluation"), std::string::npos)
      << killed.err;
  EXPECT_NE(killed.err.find("when the launcher ended the job"), std::string::npos) << killed.err;
  EXPECT_FALSE(fs::exists(g));
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  const auto checkpoint = nlohmann::json::parse(Slurp(ck));
  EXPECT_GT(checkpoint["jobs"][0].size(), 0u);
  const Result resumed = RunShell(Mpi(3, run + " --out " + g + " --checkpoint " + ck + " --resume"));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  const auto a = nlohmann::json::parse(Slurp(whole)), b = nlohmann::json::parse(Slurp(g));
  EXPECT_GT(b["replayed_evaluations"].get<int>(), 0);
  EXPECT_EQ(b["objective"]["value"], a["objective"]["value"]);
  for (const char* key : {"lambda", "gamma", "epsilon", "k_min", "k_max", "k_init"}) EXPECT_EQ(b[key], a[key]) << key;
  EXPECT_EQ(b["evaluations"], a["evaluations"]);
}

// A rank killed during validate: the line names the rank and offers no
// --resume, which validate does not have; no report is written.
TEST_F(MpiTest, KilledRankDuringValidateIsNamedWithoutAResume) {
  const std::string gains = Write("g.json", R"({"lambda": [2, 2], "gamma": [3, 4], "epsilon": [0.02, 0.02],
    "k_min": [10, 20], "k_max": [20, 25], "k_init": [15, 20], "switching": "tanh", "width": 0.05})");
  const std::string report = (dir_ / "r.json").string(), progress = (dir_ / "job.err").string();
  // Rank 1 is killed once rank 0 reports members done (its progress line),
  // not at a time: the job is then evaluating on both ranks, however slowly
  // the machine started them.
  ::setenv("ASMC_PROGRESS_EVERY", "0.2", 1);
  const Result killed = SignalRankWhen(
      Mpi(2, "validate --gains " + gains + " --ensemble 400000 --seed 3 --set simulation.duration=30 --out " + report),
      progress, 1, SIGKILL, " member runs");
  ::unsetenv("ASMC_PROGRESS_EVERY");
  EXPECT_NE(killed.code, 0);
  // Rank 0 hears of the death either as mpirun's SIGTERM (the note says
  // which rank had not answered) or as a rank that stopped answering.
  EXPECT_TRUE(killed.err.find("which rank 1 had not answered yet") != std::string::npos ||
              killed.err.find("asmc: error: MPI rank 1 of 2") != std::string::npos)
      << killed.err;
  EXPECT_TRUE(killed.err.find("Validate keeps nothing; run it again") != std::string::npos ||
              killed.err.find("validate keeps nothing; run it again") != std::string::npos)
      << killed.err;
  EXPECT_EQ(killed.err.find("--resume"), std::string::npos) << killed.err;
  EXPECT_FALSE(fs::exists(report));
}

// A hung rank (stopped by SIGSTOP): rank 0 names it within the timeout and
// ends the job with status 75; the checkpoint stays whole.
TEST_F(MpiTest, HungRankIsNamedAndTheJobEnds) {
  ::setenv("ASMC_RANK_TIMEOUT", "2", 1);
  const std::string g = (dir_ / "g.json").string(), ck = (dir_ / "ck.json").string();
  const Result hung = SignalRankWhen(
      Mpi(2,
          "tune --set simulation.duration=40 --budget 150 --ensemble 4 --seed 6 --quiet --out " + g +
              " --checkpoint " + ck + " --checkpoint-every 0",
          true),
      ck, 1, SIGSTOP);
  ::unsetenv("ASMC_RANK_TIMEOUT");
  EXPECT_EQ(hung.code, 75) << hung.err;
  EXPECT_EQ(hung.err.rfind("asmc: error: MPI rank 1 of 2 gave no answer within 2 s to evaluation", 0), 0u)
      << hung.err;
  // One line of asmc's own; Open MPI and hwloc may print warnings of theirs
  // (a container without /sys), which are not asmc's to count.
  EXPECT_EQ(AsmcLines(hung.err), 1) << "one line of asmc's: " << hung.err;
  EXPECT_NE(hung.err.find("the checkpoint keeps the evaluations it recorded before (resume with --resume)"),
            std::string::npos)
      << hung.err;
  EXPECT_FALSE(fs::exists(g));
  EXPECT_EQ(nlohmann::json::parse(Slurp(ck))["format"], "asmc-checkpoint/4");
}

// SIGINT to mpirun: as for one process, the job stops at once (mpirun
// sends SIGTERM, then SIGKILL a second later), writes the best gains so far
// and the checkpoint, leaves no temporary, and the checkpoint resumes on
// another number of ranks to the result of a run never interrupted.
TEST_F(MpiTest, SigintToMpirunWritesTheBestGainsAndACheckpointThatResumes) {
  // The interrupt comes the moment the first checkpoint exists (a state,
  // not a time): one evaluation of 150 is done, the rest still to run.
  const std::string run = "tune --set simulation.duration=120 --budget 150 --ensemble 4 --seed 6 --quiet";
  const std::string whole = (dir_ / "whole.json").string(), g = (dir_ / "g.json").string(),
                    ck = (dir_ / "ck.json").string();
  ASSERT_EQ(Run(run + " --out " + whole).code, 0);
  const std::string cmd = "sh -c '" +
                          Mpi(2, run + " --out " + g + " --checkpoint " + ck + " --checkpoint-every 0") +
                          " >/dev/null 2>" + (dir_ / "err").string() + " & pid=$!; while [ ! -e " + ck +
                          " ]; do sleep 0.02; done; kill -INT $pid; wait $pid; echo $? >" +
                          (dir_ / "code").string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_NE(std::atoi(Slurp(dir_ / "code").c_str()), 0);
  const std::string err = Slurp(dir_ / "err");
  EXPECT_NE(err.find("asmc: tuning stopped by SIGTERM; the best gains so far and the checkpoint are written"),
            std::string::npos)
      << err;
  EXPECT_EQ(err.find("-----"), std::string::npos) << "a banner of the launcher: " << err;
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name[0] != '.' && name.find(".tmp") == std::string::npos) << "left behind: " << e.path();
  }
  const auto stopped = nlohmann::json::parse(Slurp(g));
  EXPECT_EQ(stopped["stop_reason"], "interrupted");
  EXPECT_EQ(stopped["complete"], false);
  EXPECT_EQ(nlohmann::json::parse(Slurp(ck))["jobs"][0].size(), stopped["evaluations"].get<std::size_t>());
  EXPECT_LT(stopped["evaluations"].get<int>(), 150);
  const Result resumed = RunShell(Mpi(3, run + " --out " + g + " --checkpoint " + ck + " --resume"));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  const auto a = nlohmann::json::parse(Slurp(whole)), b = nlohmann::json::parse(Slurp(g));
  EXPECT_GT(b["replayed_evaluations"].get<int>(), 0);
  EXPECT_EQ(b["objective"], a["objective"]);
  for (const char* key : {"lambda", "gamma", "epsilon", "k_min", "k_max", "k_init"}) EXPECT_EQ(b[key], a[key]) << key;
  EXPECT_EQ(b["evaluations"], a["evaluations"]);
}

TEST_F(MpiTest, BadTimeoutIsOneLineAndCommandsWithoutEnsemblesRunOnRankZero) {
  ::setenv("ASMC_RANK_TIMEOUT", "soon", 1);
  const Result bad = RunShell(Mpi(2, "scenarios"));
  ::unsetenv("ASMC_RANK_TIMEOUT");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("asmc: error: ASMC_RANK_TIMEOUT: seconds a rank may take to answer, a number > 0 (got "
                         "'soon')"),
            std::string::npos)
      << bad.err;
  // Only rank 0 speaks.
  EXPECT_EQ(bad.err.find("ASMC_RANK_TIMEOUT"), bad.err.rfind("ASMC_RANK_TIMEOUT")) << bad.err;
  // The MPI build without a launcher is one process, as before.
  const Result plain = Run("scenarios");
  EXPECT_EQ(plain.code, 0);
  EXPECT_NE(plain.out.find("paper-infinity"), std::string::npos);
  // Under mpirun, a command that evaluates no ensemble runs on rank 0 only.
  const Result listed = RunShell(Mpi(3, "scenarios"));
  EXPECT_EQ(listed.code, 0) << listed.err;
  EXPECT_EQ(listed.out, plain.out);
  // -np 0 is mpirun's "one rank per core": it works, with the same output.
  const Result per_core = RunShell(std::string(ASMC_MPIEXEC) + " -np 0 " + ASMC_BINARY + " scenarios");
  EXPECT_EQ(per_core.code, 0) << per_core.err;
  EXPECT_EQ(per_core.out, plain.out);
}

}  // namespace
