#include "core/ensemble.h"

#include <type_traits>
#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <set>
#include <thread>
#include <type_traits>

#include "core/batch_simulator.h"
#include "core/reference_cache.h"
#include "core/scenario.h"
#include "core/stop.h"
#include "core/wire.h"
#include "core/wire_fields.h"

namespace asmc {
namespace {

TEST(EnsembleTest, MembersLieInTheBoxAndDependOnlyOnSeedAndIndex) {
  EnsembleSpec spec;
  spec.size = 50;
  spec.seed = 42;
  const auto a = DrawEnsemble(PaperUpperPlatform(), spec);
  ASSERT_EQ(a.size(), 50u);
  for (const auto& m : a) {
    EXPECT_GE(m.plant.m_c, 94.0);
    EXPECT_LE(m.plant.m_c, 188.0);
    EXPECT_GE(m.plant.I_zzc, 6.609);
    EXPECT_LE(m.plant.I_zzc, 13.218);
    EXPECT_GE(m.plant.I_yy, 0.139);
    EXPECT_LE(m.plant.I_yy, 0.278);
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(m.plant.F_v[i], 0.0);
      EXPECT_LE(m.plant.F_v[i], 1.0);
      EXPECT_GE(m.plant.F_s[i], 0.0);
      EXPECT_LE(m.plant.F_s[i], 2.0);
    }
    EXPECT_EQ(m.plant.r, 0.1);  // outside the box: from the base plant
  }
  // A larger ensemble starts with the same members.
  spec.size = 60;
  const auto b = DrawEnsemble(PaperUpperPlatform(), spec);
  for (std::size_t k = 0; k < 50; ++k) {
    EXPECT_EQ(a[k].plant.m_c, b[k].plant.m_c);
    EXPECT_EQ(a[k].noise_seed, b[k].noise_seed);
  }
  spec.seed = 43;
  const auto c = DrawEnsemble(PaperUpperPlatform(), spec);
  EXPECT_NE(a[0].plant.m_c, c[0].plant.m_c);
}

TEST(EnsembleTest, DrawsCoverTheBox) {
  EnsembleSpec spec;
  spec.size = 2000;
  const auto members = DrawEnsemble(PaperUpperPlatform(), spec);
  double mean = 0;
  for (const auto& m : members) mean += m.plant.m_c / 2000.0;
  EXPECT_NEAR(mean, 141.0, 3.0);  // uniform on [94, 188]: mean 141, sd of mean ~0.6
}

TEST(EnsembleTest, CornersAreTheBoxVertices) {
  EnsembleSpec spec;
  spec.size = 3;
  spec.corners = true;
  const auto members = DrawEnsemble(PaperUpperPlatform(), spec);
  ASSERT_EQ(members.size(), 35u);
  int heavy = 0;
  for (std::size_t k = 3; k < members.size(); ++k) {
    const auto& p = members[k].plant;
    EXPECT_TRUE(p.m_c == 94.0 || p.m_c == 188.0);
    EXPECT_TRUE(p.F_s[0] == 0.0 || p.F_s[0] == 2.0);
    EXPECT_EQ(p.F_s[0], p.F_s[1]);
    heavy += p.m_c == 188.0;
  }
  EXPECT_EQ(heavy, 16);
}

TEST(EnsembleTest, ValidationRejectsBadSpecs) {
  EnsembleSpec spec;
  spec.box.ranges["m_c"] = {200, 100};
  EXPECT_NE(spec.Validate().Text().find("m_c: lower bound 200 is above upper bound 100"), std::string::npos);
  spec = EnsembleSpec{};
  spec.size = 0;
  EXPECT_EQ(spec.Validate().Text().rfind("size:", 0), 0u);
  spec.corners = true;
  EXPECT_TRUE(spec.Validate().empty());
  spec = EnsembleSpec{};
  spec.box.ranges["I_yy"] = {0, 1};
  EXPECT_FALSE(spec.Validate().empty());
}

TEST(EnsembleTest, ResultsIndependentOfThreadCount) {
  Scenario sc;
  sc.simulation.duration = 4.0;
  sc.controller.switching = Switching::kSign;
  sc.simulation.noise.position = 1e-4;
  EnsembleSpec spec;
  spec.size = 6;
  spec.corners = false;
  const auto members = DrawEnsemble(sc.plant, spec);
  const auto one = EvaluateEnsemble(sc, members, 1);
  const auto two = EvaluateEnsemble(sc, members, 2);
  const auto four = EvaluateEnsemble(sc, members, 4);
  ASSERT_EQ(one.size(), members.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].ise, two[i].ise);
    EXPECT_EQ(one[i].chattering, two[i].chattering);
    EXPECT_EQ(one[i].tail_rms, four[i].tail_rms);
    EXPECT_EQ(one[i].k_highest[1], four[i].k_highest[1]);
  }
  // Different members really are different plants.
  EXPECT_NE(one[0].ise, one[1].ise);
}

// A stop request ends an evaluation in flight within a few thousand steps
// (it throws Stopped); without one the same ensemble runs as before, and a
// flag that is set but no longer watched changes nothing.
TEST(EnsembleTest, AStopRequestEndsTheEvaluationInFlight) {
  Scenario sc;
  sc.simulation.duration = 4.0;
  EnsembleSpec spec;
  spec.size = 4;
  spec.corners = false;
  const auto members = DrawEnsemble(sc.plant, spec);
  const auto before = EvaluateEnsemble(sc, members, 2);
  std::atomic<bool> flag{false};
  RunContext stopping;
  stopping.stop = &flag;
  Scenario longer = sc;
  longer.simulation.duration = 1e5;  // 1e8 steps a member: minutes of work if it ran to the end
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    flag.store(true);
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(EvaluateEnsemble(longer, members, 2, nullptr, stopping), Stopped);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stopper.join();
  EXPECT_LT(seconds, 20.0) << "the evaluation ran on after the stop request";
  EXPECT_THROW(EvaluateEnsemble(sc, members, 1, nullptr, stopping), Stopped);  // still requested: nothing runs
  // The request is the context's: an evaluation without it runs to its end.
  const auto after = EvaluateEnsemble(sc, members, 2);
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_EQ(after[i].ise, before[i].ise);
    EXPECT_EQ(after[i].k_highest[0], before[i].k_highest[0]);
  }
}

/// Every metric of two runs (every row of kMetricRows), compared exactly.
void ExpectSameMetrics(const RunMetrics& a, const RunMetrics& b, const std::string& what) {
  for (const MetricRow& row : kMetricRows) {
    switch (row.kind) {
      case MetricRow::Kind::kNumber: EXPECT_EQ(a.*row.number, b.*row.number) << what << ": " << row.name; break;
      case MetricRow::Kind::kPair:
        for (int i = 0; i < 2; ++i) EXPECT_EQ((a.*row.pair)[i], (b.*row.pair)[i]) << what << ": " << row.name << i;
        break;
      case MetricRow::Kind::kFlag: EXPECT_EQ(a.*row.flag, b.*row.flag) << what << ": " << row.name; break;
      case MetricRow::Kind::kCount: EXPECT_EQ(a.*row.count, b.*row.count) << what << ": " << row.name; break;
      case MetricRow::Kind::kText: EXPECT_EQ(a.*row.text, b.*row.text) << what << ": " << row.name; break;
    }
  }
}

// The rows name every member of RunMetrics once: each 8-byte word of the
// struct holds a member some row names (a member added without its row
// leaves a word no row covers), no two rows name one member, every name is
// new, and a run's metrics cross the wire (which the rows make) whole.
TEST(MetricRowsTest, EveryMemberHasOneRowAndCrossesTheWire) {
  RunMetrics m;
  const auto* base = reinterpret_cast<const unsigned char*>(&m);
  std::vector<bool> word(sizeof(RunMetrics) / 8, false);
  std::set<std::string> names;
  double next = 1.0;
  ForEachMetric(m, [&](const MetricRow& row, auto& v) {
    EXPECT_TRUE(names.insert(row.name).second) << row.name << " is the name of two rows";
    EXPECT_STRNE(row.meaning, "") << row.name;
    const auto* at = reinterpret_cast<const unsigned char*>(&v);
    for (std::size_t k = static_cast<std::size_t>(at - base) / 8;
         k <= (static_cast<std::size_t>(at - base) + sizeof(v) - 1) / 8; ++k)
      word[k] = true;
    using T = std::remove_reference_t<decltype(v)>;
    if constexpr (std::is_same_v<T, std::string>) v = "reason " + std::to_string(next);
    else if constexpr (std::is_array_v<T>) v[0] = next, v[1] = next + 0.5;
    else if constexpr (std::is_same_v<T, bool>) v = true;
    else v = static_cast<T>(next);
    next += 1.0;
  });
  for (std::size_t k = 0; k < word.size(); ++k) EXPECT_TRUE(word[k]) << "bytes " << 8 * k << "-" << 8 * k + 7 << " of RunMetrics: no row names this member";
  // Each row reads back the value it was given: no row shares a member.
  double expect = 1.0;
  ForEachMetric(m, [&](const MetricRow& row, const auto& v) {
    using T = std::remove_cvref_t<decltype(v)>;
    if constexpr (std::is_same_v<T, std::string>) {
      EXPECT_EQ(v, "reason " + std::to_string(expect)) << row.name;
    } else if constexpr (std::is_array_v<T>) {
      EXPECT_EQ(v[0], expect) << row.name;
    } else if constexpr (!std::is_same_v<T, bool>) {
      EXPECT_EQ(static_cast<double>(v), expect) << row.name;
    }
    expect += 1.0;
  });
  wire::Writer w;
  wire::Put(w, m);
  wire::Reader r(w.bytes());
  ExpectSameMetrics(wire::GetMetrics(r), m, "through the wire");
  r.ExpectEnd();
}

// Members with their own control period share the lanes (a lane takes the
// next member when its run ends); each still matches its one-member run.
TEST(EnsembleTest, MembersOfDifferentControlPeriodsMatchTheScalarLoop) {
  Scenario sc;
  sc.simulation.duration = 3.0;
  sc.controller.switching = Switching::kSat;
  sc.simulation.noise.position = 1e-3;
  sc.simulation.delay = true;
  EnsembleSpec spec;
  spec.size = 21;  // more members than lanes, in uneven runs
  spec.control_period = {1e-3, 5e-3};
  const auto members = DrawEnsemble(sc.plant, spec);
  std::set<long> steps;
  for (const auto& m : members) {
    EXPECT_GE(m.control_period, 1e-3);
    EXPECT_LE(m.control_period, 5e-3);
  }
  for (int threads : {1, 2, 3}) {
    const auto batch = EvaluateEnsemble(sc, members, threads);
    const auto scalar = EvaluateEnsembleScalar(sc, members, 1);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      EXPECT_EQ(batch[i].steps, std::lround(3.0 / members[i].control_period));
      EXPECT_EQ(batch[i].control_period, members[i].control_period);
      EXPECT_EQ(batch[i].ise, scalar[i].ise) << i;
      EXPECT_EQ(batch[i].chattering, scalar[i].chattering) << i;
      EXPECT_EQ(batch[i].k_highest[0], scalar[i].k_highest[0]) << i;
      EXPECT_EQ(batch[i].gain_growth, scalar[i].gain_growth) << i;
      steps.insert(batch[i].steps);
    }
  }
  EXPECT_GT(steps.size(), 10u);
  // The drawn period comes from a stream of its own: plants and noise seeds
  // are those of the same seed without it.
  EnsembleSpec plain = spec;
  plain.control_period = {0, 0};
  const auto same = DrawEnsemble(sc.plant, plain);
  for (std::size_t i = 0; i < members.size(); ++i) {
    EXPECT_EQ(same[i].plant.m_c, members[i].plant.m_c);
    EXPECT_EQ(same[i].noise_seed, members[i].noise_seed);
    EXPECT_EQ(same[i].control_period, 0.0);
  }
}

// Events drawn per member, with the field profile's encoders and drive, on
// members of different periods: each lane changes its plant at its own time,
// and the lanes give every member the scalar loop's metrics, bit for bit.
TEST(EnsembleTest, DrawnEventsMatchTheScalarLoopInEveryLane) {
  Scenario sc;
  sc.simulation.duration = 4.0;
  sc.controller.switching = Switching::kSat;
  sc.controller.width = 0.5;
  sc.simulation.encoder.ticks = 2048;
  sc.simulation.encoder.bandwidth = 50.0;
  sc.simulation.delay = 2;
  sc.simulation.actuator.lag = 0.003;
  sc.simulation.actuator.rate_limit = 8000.0;
  EnsembleSpec spec;
  spec.size = 19;
  spec.control_period = {1e-3, 3e-3};
  spec.load_time = {1.0, 3.0};
  spec.load_fraction = {-0.2, 0.5};
  spec.terrain_time = {0.5, 3.5};
  spec.terrain_coulomb = {2.5, 3.0};
  const auto members = DrawEnsemble(sc.plant, spec);
  const auto scalar = EvaluateEnsembleScalar(sc, members, 1);
  for (int threads : {1, 2}) {
    const auto batch = EvaluateEnsemble(sc, members, threads);
    for (std::size_t i = 0; i < batch.size(); ++i)
      ExpectSameMetrics(batch[i], scalar[i], "member " + std::to_string(i) + ", threads " + std::to_string(threads));
  }
  // The events matter: without them the members score otherwise.
  auto calm = members;
  for (auto& m : calm) m.events = PlantEvents{};
  const auto without = EvaluateEnsemble(sc, calm, 2);
  int moved = 0;
  for (std::size_t i = 0; i < without.size(); ++i) moved += without[i].ise != scalar[i].ise;
  EXPECT_EQ(moved, static_cast<int>(members.size()));
}

// The AVX-512 build takes 16 lanes only where they end the runs sooner
// than 8 at 1.7 times the cost of a step: runs of equal length, more than
// 8 of them and not just past a multiple of 16. The other builds run 8.
TEST(LockStepBatchLanes, SixteenOnlyWhereTheyEndSooner) {
  auto lanes = [](BatchIsa isa, std::vector<double> steps) {
    return LanesFor(isa, steps.data(), static_cast<int>(steps.size()));
  };
  auto equal = [](int n) { return std::vector<double>(static_cast<std::size_t>(n), 30000.0); };
  EXPECT_EQ(lanes(BatchIsa::kAvx512, equal(16)), 16);  // one group of 16 against two of 8
  EXPECT_EQ(lanes(BatchIsa::kAvx512, equal(32)), 16);  // 2 x 1.7 < 4
  EXPECT_EQ(lanes(BatchIsa::kAvx512, equal(47)), 16);  // 3 x 1.7 < 6
  EXPECT_EQ(lanes(BatchIsa::kAvx512, equal(24)), 8);   // 2 x 1.7 > 3
  EXPECT_EQ(lanes(BatchIsa::kAvx512, equal(33)), 8);   // 3 x 1.7 > 5
  EXPECT_EQ(lanes(BatchIsa::kAvx512, equal(8)), 8);
  EXPECT_EQ(lanes(BatchIsa::kAvx512, equal(1)), 8);
  for (BatchIsa isa : {BatchIsa::kAvx2, BatchIsa::kBaseline}) EXPECT_EQ(lanes(isa, equal(32)), 8);
  // Control periods of 1 to 5 ms over one duration: 16 runs of 6000 down
  // to 1200 steps. 16 lanes idle until the longest ends (6000 steps at 1.7
  // times the cost); 8 lanes, refilled as runs end, also end with the
  // longest (6000 steps).
  std::vector<double> drawn;
  for (int i = 0; i < 16; ++i) drawn.push_back(std::round(6.0 / (1e-3 * (1.0 + 4.0 * i / 15.0))));
  EXPECT_EQ(lanes(BatchIsa::kAvx512, drawn), 8);
  // The order given does not matter: the lanes take runs longest first.
  std::vector<double> mixed = equal(32);
  mixed[3] = 100.0;
  std::vector<double> reversed(mixed.rbegin(), mixed.rend());
  EXPECT_EQ(lanes(BatchIsa::kAvx512, mixed), lanes(BatchIsa::kAvx512, reversed));
}

struct BatchCase {
  const char* name;
  void (*configure)(Scenario&);
};

class LockStepBatchTest : public ::testing::TestWithParam<BatchCase> {};

// The lock-step batch (EvaluateEnsemble), compiled for each instruction set,
// and the one-member loop (EvaluateEnsembleScalar) give every member the same
// metrics, bit for bit, also for the chattering sign law, noise, delay,
// limits and divergence.
TEST_P(LockStepBatchTest, MembersMatchTheScalarLoopExactly) {
  Scenario sc;
  sc.simulation.duration = 6.0;
  GetParam().configure(sc);
  EnsembleSpec spec;
  // 47 members of equal runs: on one thread the AVX-512 build runs them in
  // 16 lanes (three groups, the last partial), on two in chunks of 23 and
  // 24 in 8 lanes; the other builds in 8. Lanes take new members as runs
  // end, and the last group is partial.
  spec.size = 47;
  spec.corners = false;
  const auto members = DrawEnsemble(sc.plant, spec);
  const auto scalar = EvaluateEnsembleScalar(sc, members, 1);
  // The lanes compiled for each instruction set this CPU has (docs/simd.md).
  int diverged = 0, sets = 0;
  for (BatchIsa isa : {BatchIsa::kBaseline, BatchIsa::kAvx2, BatchIsa::kAvx512}) {
    if (!CpuHas(isa)) continue;
    RunContext on;
    on.isa = isa;
    EXPECT_EQ(on.Isa(), isa);
    for (int threads : {1, 2}) {
      const auto batch = EvaluateEnsemble(sc, members, threads, nullptr, on);
      ASSERT_EQ(batch.size(), scalar.size());
      diverged = 0;
      for (std::size_t i = 0; i < batch.size(); ++i) {
        ExpectSameMetrics(batch[i], scalar[i],
                          std::string(GetParam().name) + " " + ToString(isa) + " " + std::to_string(threads) +
                              " threads, member " + std::to_string(i));
        diverged += batch[i].diverged;
      }
    }
    ++sets;
  }
  EXPECT_GE(sets, 1);  // the baseline runs everywhere
  EXPECT_EQ(RunContext{}.Isa(), CpuHas(BatchIsa::kAvx512) ? BatchIsa::kAvx512
                              : CpuHas(BatchIsa::kAvx2) ? BatchIsa::kAvx2
                                                        : BatchIsa::kBaseline);
  if (std::string(GetParam().name) == "SomeMembersDiverge") {
    EXPECT_GT(diverged, 0);
    EXPECT_LT(diverged, 47);
  } else {
    EXPECT_EQ(diverged, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Configurations, LockStepBatchTest,
    ::testing::Values(BatchCase{"PaperSign", [](Scenario&) {}},
                      BatchCase{"Sat", [](Scenario& s) { s.controller.switching = Switching::kSat; }},
                      BatchCase{"Tanh", [](Scenario& s) { s.controller.switching = Switching::kTanh; }},
                      BatchCase{"Projected",
                                [](Scenario& s) {
                                  s.controller.type = "asmc-projected";
                                  s.controller.law<AsmcLaw>().gamma = {400, 400};
                                }},
                      BatchCase{"FixedGainSmc", [](Scenario& s) { s.controller.type = "smc"; }},
                      BatchCase{"NoiseDelayLimit",
                                [](Scenario& s) {
                                  s.simulation.noise.position = 2e-3;
                                  s.simulation.noise.wheel_speed = 0.01;
                                  s.simulation.delay = true;
                                  s.simulation.torque_limit = 120.0;
                                  s.controller.switching = Switching::kSat;
                                }},
                      // The controller reads a noisy heading (its own sine and cosine),
                      // and the RK4 substep after the first takes its own.
                      BatchCase{"HeadingNoiseSubsteps",
                                [](Scenario& s) {
                                  s.simulation.duration = 3.0;  // substeps make each step dearer
                                  s.simulation.noise.heading = 3e-3;
                                  s.simulation.noise.position = 1e-3;
                                  s.simulation.substeps = 2;
                                  s.controller.switching = Switching::kTanh;
                                }},
                      BatchCase{"FrictionCompensationAndOffset",
                                [](Scenario& s) {
                                  s.controller.friction_compensation = true;
                                  s.nominal.F_v = {0.4, 0.4};
                                  s.nominal.F_s = {0.8, 0.8};
                                  s.nominal.a = 0.05;
                                  s.plant.a = 0.05;
                                  s.simulation.substeps = 2;
                                }},
                      // The field profile's second edition: encoders with a filter,
                      // a three-sample delay, a drive with a rate limit and a lag, and
                      // load and terrain changes during the run.
                      BatchCase{"EncodersDriveAndEvents",
                                [](Scenario& s) {
                                  s.simulation.noise.position = 1e-3;
                                  s.simulation.encoder.ticks = 2048;
                                  s.simulation.encoder.bandwidth = 40.0;
                                  s.simulation.delay = 3;
                                  s.simulation.actuator.lag = 0.004;
                                  s.simulation.actuator.rate_limit = 5000.0;
                                  s.simulation.torque_limit = 150.0;
                                  s.simulation.events.load_time = 2.5;
                                  s.simulation.events.load_fraction = 0.4;
                                  s.simulation.events.terrain_time = 4.0;
                                  s.simulation.events.terrain_coulomb = 2.5;
                                  s.controller.switching = Switching::kSat;
                                  s.controller.width = 0.5;
                                }},
                      BatchCase{"SomeMembersDiverge",
                                [](Scenario& s) {
                                  s.trajectory.type = TrajectoryType::kCircle;
                                  s.simulation.torque_limit = 2.0;  // only the lighter members keep up
                                  s.simulation.divergence_bound = 1.3;
                                }}),
    [](const ::testing::TestParamInfo<BatchCase>& p) { return std::string(p.param.name); });

// The sampled reference: Eval(n Ts) bit for bit, built from the second
// request on, one table per trajectory, control period and length.
TEST(ReferenceCacheTest, TablesHoldTheTrajectoryBitForBitFromTheSecondRequest) {
  ClearReferenceCache();
  const TrajectoryConfig config = Scenario().trajectory;
  const auto traj = MakeTrajectory(config);
  const double ts = 3.7e-3;
  EXPECT_EQ(CachedReference(config, *traj, ts, 500), nullptr);  // a first request builds nothing
  EXPECT_EQ(ReferenceCacheHeld().tables, 0u);
  const auto table = CachedReference(config, *traj, ts, 500);
  ASSERT_NE(table, nullptr);
  ASSERT_EQ(table->size(), 500u);
  for (long n : {0L, 1L, 137L, 499L}) {
    const ReferencePoint want = traj->Eval(static_cast<double>(n) * ts);
    const ReferencePoint& got = (*table)[static_cast<std::size_t>(n)];
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(got.p[i]), std::bit_cast<std::uint64_t>(want.p[i])) << n;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(got.v[i]), std::bit_cast<std::uint64_t>(want.v[i])) << n;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(got.a[i]), std::bit_cast<std::uint64_t>(want.a[i])) << n;
    }
  }
  EXPECT_EQ(CachedReference(config, *traj, ts, 500), table);  // the same table, not a new one
  EXPECT_EQ(ReferenceCacheHeld().tables, 1u);
  EXPECT_EQ(ReferenceCacheHeld().bytes, 500 * sizeof(ReferencePoint));
  // Another length, control period or trajectory (one ulp of amplitude) is another table.
  TrajectoryConfig wider = config;
  wider.shape.amplitude = std::nextafter(wider.shape.amplitude, 2.0);
  const auto wider_traj = MakeTrajectory(wider);
  EXPECT_EQ(CachedReference(config, *traj, ts, 499), nullptr);
  EXPECT_EQ(CachedReference(config, *traj, std::nextafter(ts, 1.0), 500), nullptr);
  EXPECT_EQ(CachedReference(wider, *wider_traj, ts, 500), nullptr);
  const auto other = CachedReference(wider, *wider_traj, ts, 500);
  ASSERT_NE(other, nullptr);
  EXPECT_NE(std::bit_cast<std::uint64_t>((*other)[100].p[0]),
            std::bit_cast<std::uint64_t>((*table)[100].p[0]));
  ClearReferenceCache();
  EXPECT_EQ(ReferenceCacheHeld().tables, 0u);
}

TEST(ReferenceCacheTest, NoTableBeyondTheBudgetOrForNoSteps) {
  ClearReferenceCache();
  const TrajectoryConfig config = Scenario().trajectory;
  const auto traj = MakeTrajectory(config);
  const std::size_t budget = 1000 * sizeof(ReferencePoint);
  for (int k = 0; k < 2; ++k) EXPECT_EQ(CachedReference(config, *traj, 1e-3, 1001, budget), nullptr);
  for (int k = 0; k < 2; ++k) EXPECT_EQ(CachedReference(config, *traj, 1e-3, 0, budget), nullptr);
  EXPECT_EQ(CachedReference(config, *traj, 1e-3, 600, budget), nullptr);
  EXPECT_NE(CachedReference(config, *traj, 1e-3, 600, budget), nullptr);
  for (int k = 0; k < 2; ++k)
    EXPECT_EQ(CachedReference(config, *traj, 2e-3, 600, budget), nullptr);  // 1200 > 1000
  EXPECT_EQ(ReferenceCacheHeld().tables, 1u);
  ClearReferenceCache();
}

// A tuning job evaluates the same members again and again: from the second
// evaluation on the lanes read the sampled references, and every member
// keeps the metrics of the one-member loop, bit for bit.
TEST(EnsembleTest, RepeatedEvaluationsReadSampledReferencesAndKeepTheirBits) {
  ClearReferenceCache();
  Scenario sc;
  sc.simulation.duration = 2.0;
  sc.controller.switching = Switching::kSat;
  sc.simulation.noise.position = 1e-3;
  EnsembleSpec spec;
  spec.size = 19;
  spec.control_period = {1e-3, 5e-3};
  const auto members = DrawEnsemble(sc.plant, spec);
  const auto scalar = EvaluateEnsembleScalar(sc, members, 1);
  for (int round = 0; round < 3; ++round) {
    const auto batch = EvaluateEnsemble(sc, members, 1 + round % 2);
    ASSERT_EQ(batch.size(), scalar.size());
    for (std::size_t i = 0; i < batch.size(); ++i)
      ExpectSameMetrics(batch[i], scalar[i],
                        "round " + std::to_string(round) + ", member " + std::to_string(i));
    // None after the first evaluation; one per member (each its own period) after the second.
    EXPECT_EQ(ReferenceCacheHeld().tables, round == 0 ? 0u : members.size()) << round;
  }
  ClearReferenceCache();
}

}  // namespace
}  // namespace asmc

namespace asmc {
namespace {

/// A runner like an MPI job's: every member crosses the wire format, in
/// reversed order and one at a time, and its metrics cross back.
std::vector<RunMetrics> ThroughTheWire(const Scenario& scenario, const std::vector<EnsembleMember>& members,
                                       int threads, EnsemblePath* path, const RunContext&) {
  wire::Writer w;
  wire::PutEvaluationScenario(w, scenario);
  for (const EnsembleMember& m : members) wire::Put(w, m);
  const std::string request = w.Take();
  wire::Reader r(request);
  const Scenario copy = wire::GetEvaluationScenario(r);
  std::vector<EnsembleMember> received;
  while (!r.AtEnd()) received.push_back(wire::GetMember(r));
  std::vector<RunMetrics> out(members.size());
  for (std::size_t k = received.size(); k-- > 0;) {
    wire::Writer back;
    wire::Put(back, EvaluateEnsembleHere(copy, {received[k]}, threads, path).front());
    wire::Reader rb(back.bytes());
    out[k] = wire::GetMetrics(rb);
    rb.ExpectEnd();
  }
  return out;
}

// Where members run never changes their metrics: a runner that sends the
// scenario and the members through the wire format, one member at a time,
// gives EvaluateEnsemble the metrics it gives in one process, bit for bit,
// for plants of every friction model, a waypoint path and every law.
TEST(WireTest, ARunnerThroughTheWireGivesTheSameMetrics) {
  Scenario sc;
  sc.simulation.duration = 3.0;
  sc.simulation.noise.position = 1e-3;
  sc.simulation.delay = true;
  sc.simulation.torque_limit = 120.0;
  sc.controller.switching = Switching::kTanh;
  sc.trajectory.type = TrajectoryType::kWaypoints;
  sc.trajectory.t = {0.0, 1.0, 2.0, 3.0};
  sc.trajectory.x = {0.0, 0.5, 1.0, 1.2};
  sc.trajectory.y = {0.0, 0.1, 0.4, 0.9};
  EnsembleSpec spec;
  spec.size = 5;
  spec.control_period = {0.001, 0.004};
  std::vector<EnsembleMember> members = DrawEnsemble(sc.plant, spec);
  members[1].plant.friction = "stribeck";
  members[2].plant.SetCoulombWidth(0.05);
  for (const char* law : {"asmc", "smc", "super-twisting"}) {
    sc.controller.type = law;
    const auto here = EvaluateEnsemble(sc, members, 2);
    RunContext wired;
    wired.runner = &ThroughTheWire;
    const auto there = EvaluateEnsemble(sc, members, 1, nullptr, wired);
    ASSERT_EQ(here.size(), there.size());
    for (std::size_t i = 0; i < here.size(); ++i) {
      ExpectSameMetrics(here[i], there[i], std::string(law) + " member " + std::to_string(i));
      EXPECT_EQ(here[i].layer_slope, there[i].layer_slope);
      EXPECT_EQ(here[i].windup_rate, there[i].windup_rate);
      EXPECT_EQ(here[i].control_period, there[i].control_period);
    }
    EXPECT_NE(here[0].ise, here[1].ise);
  }
}

/// Gives every member that travels a value of its own (numbers 1, 2, ...,
/// texts "text 1", ..., two elements a vector) and counts the bytes the
/// wire should carry for it; a struct of plain members keeps its defaults.
struct Marker {
  double next = 1.0;
  std::size_t bytes = 0;
  template <typename T>
  void operator()(T& v) {
    if constexpr (std::is_same_v<T, std::string>) {
      v = "text " + std::to_string(next++);
      bytes += 8 + v.size();
    } else if constexpr (wire::kHasFields<T>) {
      wire::ForEachSentField(v, *this);
    } else if constexpr (wire::kIsTuple<T>) {
      std::apply([this](auto&... e) { ((*this)(e), ...); }, v);
    } else if constexpr (wire::kIsVector<T>) {
      v.resize(2);
      bytes += 8;
      for (auto& e : v) (*this)(e);
    } else if constexpr (std::is_same_v<T, bool>) {
      v = !v;
      bytes += 1;
    } else if constexpr (std::is_arithmetic_v<T>) {
      v = static_cast<T>(next++);
      bytes += sizeof(T);
    } else if constexpr (std::is_same_v<T, std::array<std::string, 2>>) {
      (*this)(v[0]), (*this)(v[1]);
    } else {
      static_assert(std::is_trivially_copyable_v<T>);
      bytes += sizeof(T);  // an enum, a pair, a struct of plain members: its bytes
    }
  }
};

/// Every member that travels compares equal after the trip (a struct of
/// plain members, which travels as its bytes, is left out: its padding
/// need not come back).
template <typename T>
void ExpectSameSent(const T& a, const T& b, const std::string& where) {
  if constexpr (wire::kHasFields<T>) {
    std::apply([&](auto... member) { (ExpectSameSent(a.*member, b.*member, where), ...); }, wire::Fields<T>::kSent);
  } else if constexpr (std::is_same_v<T, std::string> || std::is_arithmetic_v<T> || std::is_enum_v<T> ||
                       std::is_same_v<T, std::array<double, 2>> || std::is_same_v<T, std::vector<double>> ||
                       std::is_same_v<T, std::array<std::string, 2>>) {
    EXPECT_EQ(a, b) << where;
  } else if constexpr (wire::kIsVector<T>) {
    EXPECT_EQ(a.size(), b.size()) << where;
  }
}

/// Gives every sent member of `value` a value of its own, sends it and
/// reads it back: the same values, in as many bytes as the members take,
/// and nothing left over. Returns what came back.
template <typename T>
T ExpectRoundTrip(T value, void (*put)(wire::Writer&, const T&), T (*get)(wire::Reader&), const std::string& where) {
  Marker marks;
  marks(value);
  wire::Writer w;
  put(w, value);
  EXPECT_EQ(w.bytes().size(), marks.bytes) << where;
  wire::Reader r(w.bytes());
  T back = get(r);
  ExpectSameSent(back, value, where);
  EXPECT_NO_THROW(r.ExpectEnd()) << where;
  return back;
}

/// The 8-byte words of T that a member of either list covers; a member
/// named twice, or in both lists, is a failure.
template <typename T>
void ExpectEveryWordListed(const char* name) {
  const T object{};
  const auto* base = reinterpret_cast<const unsigned char*>(&object);
  std::vector<int> word((sizeof(T) + 7) / 8, 0);
  std::set<std::ptrdiff_t> offsets;
  auto mark = [&](auto... member) {
    [[maybe_unused]] auto one = [&](auto m) {
      const auto* at = reinterpret_cast<const unsigned char*>(&(object.*m));
      const std::ptrdiff_t offset = at - base;
      EXPECT_TRUE(offsets.insert(offset).second) << name << ": the member at byte " << offset << " is listed twice";
      for (std::size_t k = static_cast<std::size_t>(offset) / 8;
           k <= (static_cast<std::size_t>(offset) + sizeof(object.*m) - 1) / 8; ++k)
        ++word[k];
    };
    (one(member), ...);
  };
  std::apply(mark, wire::Fields<T>::kSent);
  std::apply(mark, wire::Fields<T>::kNotSent);
  for (std::size_t k = 0; k < word.size(); ++k)
    EXPECT_GT(word[k], 0) << "bytes " << 8 * k << "-" << 8 * k + 7 << " of " << name
                          << ": a member neither list of core/wire_fields.h names";
}

// Every member of a struct that crosses the wire is in its list of sent
// members or of members an evaluation does not read: each 8-byte word of
// the struct holds a member one of the lists names (a member added to
// neither leaves a word uncovered), none is named twice, and a scenario, a
// member and a plant whose every sent member has a value of its own come
// back with those values, in as many bytes as the members take; what is
// not sent comes back at its default.
TEST(WireFieldsTest, EveryMemberIsSentOrNamedAsNotSent) {
  ExpectEveryWordListed<PlatformParams>("PlatformParams");
  ExpectEveryWordListed<ControllerConfig>("ControllerConfig");
  ExpectEveryWordListed<TrajectoryConfig>("TrajectoryConfig");
  ExpectEveryWordListed<ContactModel>("ContactModel");
  ExpectEveryWordListed<TerrainOptions>("TerrainOptions");
  ExpectEveryWordListed<Scenario>("Scenario");
  ExpectEveryWordListed<EnsembleMember>("EnsembleMember");

  // What is not sent comes back as a default scenario has it.
  Scenario sc;
  sc.name = "not sent";
  sc.plant.m_c = 1234.0;
  const Scenario back = ExpectRoundTrip(sc, &wire::PutEvaluationScenario, &wire::GetEvaluationScenario, "scenario");
  EXPECT_EQ(back.name, Scenario{}.name);
  EXPECT_EQ(back.plant.m_c, Scenario{}.plant.m_c);
  ExpectRoundTrip(EnsembleMember{}, static_cast<void (*)(wire::Writer&, const EnsembleMember&)>(&wire::Put),
                  &wire::GetMember, "member");
  ExpectRoundTrip(PlatformParams{}, static_cast<void (*)(wire::Writer&, const PlatformParams&)>(&wire::Put),
                  &wire::GetPlatform, "plant");
}

// A message cut short, at any byte, is refused; it is never read past its end.
TEST(WireTest, ATruncatedMessageIsRefusedAtEveryCut) {
  Scenario sc;
  sc.trajectory.t = {0.0, 1.0};
  sc.trajectory.x = {0.0, 1.0};
  sc.trajectory.y = {0.0, 0.0};
  wire::Writer w;
  wire::PutEvaluationScenario(w, sc);
  wire::Put(w, EnsembleMember{});
  RunMetrics m;
  m.divergence_reason = "speed bound";
  wire::Put(w, m);
  const std::string whole = w.Take();
  for (std::size_t cut = 0; cut < whole.size(); ++cut) {
    wire::Reader r(std::string_view(whole).substr(0, cut));
    EXPECT_THROW(
        {
          wire::GetEvaluationScenario(r);
          wire::GetMember(r);
          wire::GetMetrics(r);
        },
        std::runtime_error)
        << "cut at " << cut;
  }
  wire::Reader r(whole);
  wire::GetEvaluationScenario(r);
  wire::GetMember(r);
  EXPECT_EQ(wire::GetMetrics(r).divergence_reason, "speed bound");
  EXPECT_NO_THROW(r.ExpectEnd());
}

}  // namespace
}  // namespace asmc
