// The field profile's sensors, drive and events (docs/model.md): encoders
// that count whole ticks and difference them, a delay of any whole number
// of samples, a drive with a torque rate limit and a first-order lag, and a
// plant whose load and terrain change during a run.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "core/closed_loop.h"
#include "core/ensemble.h"
#include "core/laws.h"
#include "core/scenario.h"
#include "core/simulator.h"

namespace asmc {
namespace {

constexpr int kT1 = 4, kT2 = 5, kW1 = 6, kW2 = 7, kTau1 = 8, kTau2 = 9;  // log columns

Scenario Short(double duration = 3.0) {
  Scenario sc;
  sc.simulation.duration = duration;
  sc.controller.switching = Switching::kSat;
  return sc;
}

// The controller reads each wheel's angle as whole ticks and its speed as the
// backward difference of those angles over Ts: at 2 ms a 2048-tick encoder
// reads speeds in steps of 2 pi / 2048 / 0.002 = 1.534 rad/s.
TEST(EncoderTest, AnglesAreWholeTicksAndSpeedsTheirDifference) {
  Scenario sc = Short();
  sc.simulation.control_period = 2e-3;
  sc.simulation.encoder.ticks = 2048;
  std::vector<LogRow> log;
  RunScenario(sc, nullptr, 0, &log);
  ASSERT_EQ(log.size(), 1500u);
  const double tick = 2.0 * std::numbers::pi / 2048;
  const double quantum = tick / 2e-3;
  EXPECT_NEAR(quantum, 1.534, 1e-3);
  int moving = 0;
  for (std::size_t n = 1; n < log.size(); ++n) {
    for (int c : {kT1, kT2}) {
      const double ticks = log[n][c] / tick;
      EXPECT_NEAR(ticks, std::round(ticks), 1e-6) << "row " << n;
    }
    for (int i = 0; i < 2; ++i) {
      const double diff = (log[n][kT1 + i] - log[n - 1][kT1 + i]) / 2e-3;
      EXPECT_NEAR(log[n][kW1 + i], diff, 1e-9) << "row " << n;
      const double steps = log[n][kW1 + i] / quantum;
      EXPECT_NEAR(steps, std::round(steps), 1e-6) << "row " << n;
    }
    moving += log[n][kW1] != 0.0;
  }
  EXPECT_GT(moving, 1000);  // the wheels turn: the check read real differences
}

// With a bandwidth, the estimate is the first-order filter of that
// difference: w[n] = w[n-1] + (1 - exp(-2 pi f Ts)) (raw[n] - w[n-1]).
TEST(EncoderTest, FilteredSpeedFollowsItsRecursion) {
  Scenario sc = Short();
  sc.simulation.encoder.ticks = 4096;
  sc.simulation.encoder.bandwidth = 25.0;
  std::vector<LogRow> log;
  RunScenario(sc, nullptr, 0, &log);
  const double ts = sc.simulation.control_period;
  const double a = 1.0 - std::exp(-2.0 * std::numbers::pi * 25.0 * ts);
  double spread_raw = 0.0, spread_filtered = 0.0;
  for (std::size_t n = 1; n < log.size(); ++n) {
    for (int i = 0; i < 2; ++i) {
      const double raw = (log[n][kT1 + i] - log[n - 1][kT1 + i]) / ts;
      const double expected = log[n - 1][kW1 + i] + a * (raw - log[n - 1][kW1 + i]);
      EXPECT_NEAR(log[n][kW1 + i], expected, 1e-9) << "row " << n;
      if (n > 1) {
        const double raw_before = (log[n - 1][kT1 + i] - log[n - 2][kT1 + i]) / ts;
        spread_raw += std::abs(raw - raw_before);
        spread_filtered += std::abs(log[n][kW1 + i] - log[n - 1][kW1 + i]);
      }
    }
  }
  EXPECT_LT(spread_filtered, 0.5 * spread_raw);  // the filter smooths the quantised speed
}

// The drive by itself: a constant command of 10 N m through a delay of d
// samples, a rate limit and a lag reaches the wheel as the closed forms say.
TEST(DriveTest, DelayRateLimitAndLagHaveTheirClosedForms) {
  const double ts = 1e-3;
  for (int delay : {0, 1, 3, 7}) {
    SimOptions o;
    o.control_period = ts;
    o.delay = delay;
    o.torque_limit = 8.0;            // the command of 10 is limited to 8 first
    o.actuator.rate_limit = 2000.0;  // 2 N m per period
    o.actuator.lag = 0.01;
    ASSERT_TRUE(o.Validate().empty()) << o.Validate().Text();
    LoopConfig c;
    c.SetPlantSide(o);
    const LoopTiming<double> timing = MakeTiming(c, ts, 1.0, 1, o.events);
    LoopState<double, SmcLaw> st;
    ResetLoop(c, SmcLaw{}, st);
    const double cmd[2] = {10.0, -10.0};
    double slew = 0.0, lagged = 0.0;
    for (int n = 0; n < 60; ++n) {
      double tau[2];
      DriveTorque(c, timing, cmd, st, tau);
      // What the wheel should receive: 0 for the first d samples, then the
      // limited command rising 2 N m per period, through the lag.
      const double limited = n < delay ? 0.0 : 8.0;
      slew = slew + std::clamp(limited - slew, -2.0, 2.0);
      lagged = lagged + (1.0 - std::exp(-ts / 0.01)) * (slew - lagged);
      EXPECT_NEAR(tau[0], lagged, 1e-12) << "delay " << delay << ", n " << n;
      EXPECT_NEAR(tau[1], -lagged, 1e-12) << "delay " << delay << ", n " << n;
      if (n < delay) {
        EXPECT_EQ(tau[0], 0.0);
      }
    }
    // The lag's step response: after the ramp, 8 (1 - exp(-t/T)) shifted.
    EXPECT_GT(lagged, 8.0 * (1.0 - std::exp(-(60 - delay - 4) * ts / 0.01)) - 1e-9);
    EXPECT_LT(lagged, 8.0);
  }
}

// A delay of d samples in the closed loop: the torque applied at row n is
// what the controller commanded from row n - d's reading.
TEST(DriveTest, ClosedLoopAppliesTheCommandOfDSamplesAgo) {
  for (int d : {1, 4}) {
    Scenario sc = Short(1.0);
    sc.simulation.delay = d;
    std::vector<LogRow> log;
    RunScenario(sc, nullptr, 0, &log);
    const auto controller = MakeController(sc.controller, sc.nominal);
    const auto trajectory = MakeTrajectory(sc.trajectory);
    ControllerState state;
    controller->Reset(state);
    for (std::size_t n = 0; n + d < log.size(); ++n) {
      double x[kStateSize];
      for (int j = 0; j < kStateSize; ++j) x[j] = log[n][1 + j];
      ControlOutput out;
      controller->Step(x, trajectory->Eval(log[n][0]), sc.simulation.control_period, state, out);
      ASSERT_NEAR(log[n + d][kTau1], out.tau[0], 1e-9) << "delay " << d << ", row " << n;
      ASSERT_NEAR(log[n + d][kTau2], out.tau[1], 1e-9) << "delay " << d << ", row " << n;
      if (n < static_cast<std::size_t>(d)) {
        EXPECT_EQ(log[n][kTau1], 0.0);
      }
    }
  }
}

// An event at t = 0 is the changed plant from the start, bit for bit; an
// event after the run is none; an event in the middle leaves the run
// before it untouched and changes it after.
TEST(EventTest, LoadAndTerrainChangesActAtTheirTimes) {
  Scenario sc = Short(4.0);
  PlantEvents e;
  e.load_fraction = 0.45;
  e.terrain_coulomb = 2.5;
  e.terrain_viscous = 0.3;
  e.load_time = e.terrain_time = 0.0;
  sc.simulation.events = e;
  std::vector<LogRow> with_events, changed_plant, none, middle;
  RunScenario(sc, nullptr, 0, &with_events);
  Scenario pre = Short(4.0);
  pre.plant = AfterEvents(sc.plant, e);
  EXPECT_DOUBLE_EQ(pre.plant.m_c, sc.plant.m_c * 1.45);
  EXPECT_DOUBLE_EQ(pre.plant.I_zzc, sc.plant.I_zzc * 1.45);
  EXPECT_DOUBLE_EQ(pre.plant.F_s[0], sc.plant.F_s[0] + 2.5);
  EXPECT_DOUBLE_EQ(pre.plant.F_v[1], sc.plant.F_v[1] + 0.3);
  RunScenario(pre, nullptr, 0, &changed_plant);
  ASSERT_EQ(with_events.size(), changed_plant.size());
  for (std::size_t n = 0; n < with_events.size(); ++n)
    for (int j = 0; j < 18; ++j) ASSERT_EQ(with_events[n][j], changed_plant[n][j]) << n << " " << j;

  Scenario late = Short(4.0);
  late.simulation.events = e;
  late.simulation.events.load_time = late.simulation.events.terrain_time = 100.0;
  std::vector<LogRow> plain;
  RunScenario(late, nullptr, 0, &none);
  RunScenario(Short(4.0), nullptr, 0, &plain);
  for (std::size_t n = 0; n < plain.size(); ++n)
    for (int j = 0; j < 18; ++j) ASSERT_EQ(none[n][j], plain[n][j]);

  Scenario mid = Short(4.0);
  mid.simulation.events = e;
  mid.simulation.events.load_time = 2.0;
  mid.simulation.events.terrain_time = 3.0;
  RunScenario(mid, nullptr, 0, &middle);
  // Row n holds the state at n Ts; the plant changes over [2 s, 2 s + Ts).
  for (std::size_t n = 0; n <= 2000; ++n)
    for (int j = 0; j < 18; ++j) ASSERT_EQ(middle[n][j], plain[n][j]) << "row " << n;
  EXPECT_NE(middle[2002][kW1], plain[2002][kW1]);
  // Across each event, the logged state is one RK4 step of the plant as it
  // is after the event (loaded first, then also on the new terrain), and not
  // of the plant before it.
  PlantEvents load_only = e;
  load_only.terrain_time = std::numeric_limits<double>::infinity();
  const struct {
    std::size_t row;
    PlatformParams now, before;
  } steps[] = {{2000, AfterEvents(sc.plant, load_only), sc.plant},
               {3000, AfterEvents(sc.plant, e), AfterEvents(sc.plant, load_only)}};
  for (const auto& step : steps) {
    double x[kStateSize], y[kStateSize];
    for (int j = 0; j < kStateSize; ++j) x[j] = y[j] = middle[step.row][1 + j];
    const double tau[2] = {middle[step.row][kTau1], middle[step.row][kTau2]};
    Rk4Step(MakeWheelModel(step.now), x, tau, sc.simulation.control_period);
    Rk4Step(MakeWheelModel(step.before), y, tau, sc.simulation.control_period);
    for (int j = 0; j < kStateSize; ++j) EXPECT_EQ(x[j], middle[step.row + 1][1 + j]) << step.row << " " << j;
    EXPECT_NE(y[kOmega1], middle[step.row + 1][kW1]) << step.row;
  }
}

// A closed-loop record (asmc simulate --record-log) under a scenario with
// events and encoders: the plant changes at its time, and the log holds the
// wheels as they turn (the record's own sensor model quantises them).
TEST(EventTest, ClosedLoopRecordsFollowTheEvents) {
  Scenario sc = Short(3.0);
  sc.record.excitation = ExcitationType::kClosedLoop;
  sc.record.duration = 3.0;
  sc.record.sample_rate = 1000.0;
  sc.simulation.encoder.ticks = 1024;
  const std::vector<LogSample> calm = RecordScenarioLog(sc);
  sc.simulation.events.load_time = 1.5;
  sc.simulation.events.load_fraction = 0.5;
  const std::vector<LogSample> loaded = RecordScenarioLog(sc);
  ASSERT_EQ(calm.size(), loaded.size());
  for (std::size_t n = 0; n <= 1500; ++n) ASSERT_EQ(calm[n].omega[0], loaded[n].omega[0]) << n;
  EXPECT_NE(calm[1600].omega[0], loaded[1600].omega[0]);
  const double tick = 2.0 * std::numbers::pi / 1024;
  int off_tick = 0;
  for (const LogSample& s : calm) off_tick += std::abs(s.theta[0] / tick - std::round(s.theta[0] / tick)) > 1e-6;
  EXPECT_GT(off_tick, 1000);  // the simulation's encoders do not quantise the record
}

TEST(EventTest, BadOptionsAreRefusedWithTheirKey) {
  SimOptions o;
  o.delay = 33;
  EXPECT_EQ(o.Validate().key, "delay");
  o = SimOptions{};
  o.encoder.ticks = -1;
  EXPECT_EQ(o.Validate().key, "encoder.ticks");
  o = SimOptions{};
  o.encoder.bandwidth = 10.0;  // without encoders
  EXPECT_EQ(o.Validate().key, "encoder.bandwidth");
  o = SimOptions{};
  o.actuator.lag = -0.1;
  EXPECT_EQ(o.Validate().key, "actuator.lag");
  o = SimOptions{};
  o.actuator.rate_limit = 0.0;
  EXPECT_EQ(o.Validate().key, "actuator.rate_limit");
  o = SimOptions{};
  o.events.load_time = 1.0;
  o.events.load_fraction = -0.95;  // a cart cannot lose 95 % of its mass
  EXPECT_EQ(o.Validate().key, "events.load_fraction");
  o = SimOptions{};
  o.events.terrain_time = std::nan("");
  EXPECT_EQ(o.Validate().key, "events.terrain_time");
  EnsembleSpec spec;
  spec.load_fraction = {0.4, 0.5};  // a size without a time
  EXPECT_EQ(spec.Validate().key, "load_fraction");
  spec = EnsembleSpec{};
  spec.terrain_time = {-1.0, 5.0};
  EXPECT_EQ(spec.Validate().key, "terrain_time");
}

// Drawn events stay inside their ranges, come from a stream of their own (the
// plants, seeds and periods of a seed do not move), and differ per member.
TEST(EventTest, DrawnEventsLieInTheirRangesAndLeaveThePlantsAlone) {
  EnsembleSpec spec;
  spec.size = 64;
  spec.control_period = {1e-3, 4e-3};
  const auto plain = DrawEnsemble(PaperUpperPlatform(), spec);
  spec.load_time = {10.0, 20.0};
  spec.load_fraction = {-0.2, 0.5};
  spec.terrain_time = {5.0, 25.0};
  spec.terrain_coulomb = {2.5, 3.0};
  spec.terrain_viscous = {0.0, 0.2};
  ASSERT_TRUE(spec.Validate().empty());
  const auto drawn = DrawEnsemble(PaperUpperPlatform(), spec);
  ASSERT_EQ(drawn.size(), plain.size());
  int lighter = 0;
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    EXPECT_EQ(drawn[k].plant.m_c, plain[k].plant.m_c);
    EXPECT_EQ(drawn[k].noise_seed, plain[k].noise_seed);
    EXPECT_EQ(drawn[k].control_period, plain[k].control_period);
    EXPECT_FALSE(plain[k].events.Any());
    const PlantEvents& e = drawn[k].events;
    EXPECT_GE(e.load_time, 10.0);
    EXPECT_LE(e.load_time, 20.0);
    EXPECT_GE(e.load_fraction, -0.2);
    EXPECT_LE(e.load_fraction, 0.5);
    EXPECT_GE(e.terrain_time, 5.0);
    EXPECT_LE(e.terrain_time, 25.0);
    EXPECT_GE(e.terrain_coulomb, 2.5);
    EXPECT_LE(e.terrain_coulomb, 3.0);
    lighter += e.load_fraction < 0.0;
    if (k > 0) {
      EXPECT_NE(e.load_time, drawn[k - 1].events.load_time);
    }
  }
  EXPECT_GT(lighter, 4);  // the load goes down as well as up
}

}  // namespace
}  // namespace asmc
