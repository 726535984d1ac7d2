// The MuJoCo plant engine against physics (docs/contact.md): where contact
// physics and the reduced model agree (no slip), what a slope and ice do
// (closed forms and signs), odometry on the reduced engine, and the bad
// inputs a user can give. Built where MuJoCo is found.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "app/errors.h"
#include "app/scenario_io.h"
#include "contact/engine.h"
#include "core/plant_engine.h"
#include "core/scenario.h"

namespace asmc {
namespace {

namespace fs = std::filesystem;

class ContactTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { contact::RegisterEngines(); }
};

Scenario Paper() {
  app::ScenarioRequest request;
  return app::LoadScenario(request).scenario;
}

struct Traced {
  RunResult result;
  std::vector<LogRow> log;
  std::vector<ContactRow> contact;
};

Traced RunOf(const Scenario& sc) {
  Traced r;
  r.result = RunScenario(sc, nullptr, 0, &r.log, nullptr, nullptr, &r.contact);
  return r;
}

// Means of a signal over windows of `w` samples (the chattering of a sign
// law averages out; what the drive delivers on average must agree).
std::vector<double> WindowMeans(const std::vector<double>& v, std::size_t w) {
  std::vector<double> out;
  for (std::size_t k = 0; k + w <= v.size(); k += w) {
    double s = 0.0;
    for (std::size_t j = k; j < k + w; ++j) s += v[j];
    out.push_back(s / static_cast<double>(w));
  }
  return out;
}

// With tyres that grip (friction 10: the largest traction share stays
// well below 1), frictionless casters and flat ground, the paper's run on MuJoCo stays
// within the contact's creep of the reduced engine's: the soft contact
// (solref 0.02 s) lets a tyre creep about 0.2 % under torque, which the
// loop corrects from the true pose; over the 30 s lemniscate that is at
// most 1 cm of position (measured 2.4 mm).
TEST_F(ContactTest, WithoutSlipThePaperRunAgreesWithTheReducedEngine) {
  Scenario reduced = Paper();
  Scenario mujoco = reduced;
  mujoco.contact.engine = PlantEngine::kMujoco;
  mujoco.plant.contact.tyre_friction = {10.0, 10.0};
  const Traced a = RunOf(reduced), b = RunOf(mujoco);
  ASSERT_FALSE(b.result.metrics.diverged) << b.result.metrics.divergence_reason;
  ASSERT_EQ(a.log.size(), b.log.size());
  EXPECT_LT(b.result.metrics.traction_peak, 1.0);
  double worst = 0.0;
  for (std::size_t k = 0; k < a.log.size(); ++k)
    worst = std::max(worst, std::hypot(a.log[k][1] - b.log[k][1], a.log[k][2] - b.log[k][2]));
  EXPECT_LT(worst, 0.01) << "largest position difference over the run [m]";
  EXPECT_GT(worst, 1e-5) << "two engines that agree to the bit are one engine";
  // The smooth law (a boundary layer) gives torques to compare sample by
  // sample: their 0.1 s means within 10 % of their RMS.
  for (Scenario* s : {&reduced, &mujoco}) {
    s->controller.switching = Switching::kSat;
    s->controller.width = 0.05;
  }
  const Traced c = RunOf(reduced), d = RunOf(mujoco);
  for (int wheel = 0; wheel < 2; ++wheel) {
    std::vector<double> p, q;
    for (const LogRow& row : c.log) p.push_back(wheel == 0 ? row[8] : row[9]);
    for (const LogRow& row : d.log) q.push_back(wheel == 0 ? row[8] : row[9]);
    const auto mp = WindowMeans(p, 100), mq = WindowMeans(q, 100);
    double diff = 0.0, rms = 0.0;
    for (std::size_t k = 0; k < mp.size(); ++k) diff += (mp[k] - mq[k]) * (mp[k] - mq[k]), rms += mp[k] * mp[k];
    EXPECT_LT(std::sqrt(diff), 0.1 * std::sqrt(rms)) << "wheel " << wheel + 1;
  }
  // Contact physics costs tail error: the reduced model is the optimist.
  EXPECT_GT(b.result.metrics.tail_rms, a.result.metrics.tail_rms);
}

// Released at rest on a 5 degree slope, without torque or axle friction,
// the platform rolls down it as a body of mass M = m_c + 2 m_w with two
// wheels of spin inertia I_yy: a = g sin(theta) M / (M + 2 I_yy / r^2),
// x(t) = -a t^2 / 2, with no sideways motion and no turn.
TEST_F(ContactTest, ReleasedOnASlopeItRollsAsTheClosedFormSays) {
  Scenario sc = Paper();
  sc.contact.engine = PlantEngine::kMujoco;
  sc.terrain.slope = 5.0;
  PlatformParams p = sc.plant;
  p.F_v = {0.0, 0.0}, p.F_s = {0.0, 0.0}, p.tau_offset = {0.0, 0.0};
  contact::MujocoPlant plant(sc, p, 1e-3);
  plant.Reset(InitialState{});
  const WheelModel<double> frictionless = MakeWheelModel(p);
  const double tau[2] = {0.0, 0.0};
  const double T = 2.0;
  for (int k = 0; k < 2000; ++k) plant.Advance(tau, frictionless);
  double x[kStateSize];
  plant.Read(x);
  const double M = p.TotalMass();
  const double a = kGravity * std::sin(5.0 * std::numbers::pi / 180.0) * M / (M + 2.0 * p.I_yy / (p.r * p.r));
  const double expected = -0.5 * a * T * T;
  EXPECT_NEAR(x[kX], expected, 0.01 * std::abs(expected)) << "closed form " << expected << " m";
  EXPECT_NEAR(x[kY], 0.0, 1e-3);
  EXPECT_NEAR(x[kPhi], 0.0, 1e-3);
  // The wheels roll: r omega is the speed down the slope.
  EXPECT_NEAR(p.r * x[kOmega1], -a * T, 0.02 * a * T);
}

// On ice (tyre friction 0.05) a wheel torque step far above what the tyres
// carry (r mu N, about 5 N m a wheel) spins the wheels: the slip ratio
// stays near 1, and the distance slipped (the tyre's surface travel r theta
// less the ground travelled) grows while the torque is held; the platform
// still accelerates at about mu g, what the tyres can give.
TEST_F(ContactTest, OnIceATorqueStepSpinsTheWheels) {
  Scenario sc = Paper();
  sc.contact.engine = PlantEngine::kMujoco;
  PlatformParams p = sc.plant;
  p.contact.tyre_friction = {0.05, 0.05};
  contact::MujocoPlant plant(sc, p, 1e-3);
  plant.Reset(InitialState{});
  const WheelModel<double> model = MakeWheelModel(p);
  const double tau[2] = {40.0, 40.0};
  std::vector<double> slipped;
  double x[kStateSize];
  for (int k = 0; k < 1000; ++k) {
    plant.Advance(tau, model);
    if (k % 100 == 99) {
      plant.Read(x);
      EXPECT_GT(plant.Contact(0).slip, 0.5) << "at " << k + 1 << " ms";
      slipped.push_back(p.r * x[kTheta1] - x[kX]);
    }
  }
  for (std::size_t k = 1; k < slipped.size(); ++k) EXPECT_GT(slipped[k], slipped[k - 1]) << "sample " << k;
  const double mu_g = 0.05 * kGravity;
  EXPECT_NEAR(x[kX], 0.5 * mu_g, 0.1 * 0.5 * mu_g) << "x(1 s) = mu g / 2";
  // The filtered normal load: the static split, less what the drive's
  // reaction torque (tau_1 + tau_2, pitching the chassis) moves onto a
  // caster at its distance d_c, shared by the two wheels; within 5 %.
  const double expected_load = plant.StaticLoad(0) - (tau[0] + tau[1]) / (2.0 * p.contact.caster_distance);
  EXPECT_NEAR(plant.Contact(0).normal, expected_load, 0.05 * plant.StaticLoad(0));
}

// A load event (a payload put on while rolling) changes the chassis's mass
// and nothing else: the pose and the wheel speeds go on without a jump, and
// the tyres' normal load grows by the payload's weight share.
TEST_F(ContactTest, ALoadEventKeepsTheStateAndAddsItsWeight) {
  Scenario sc = Paper();
  sc.contact.engine = PlantEngine::kMujoco;
  PlatformParams p = sc.plant;
  contact::MujocoPlant plant(sc, p, 1e-3);
  plant.Reset(InitialState{});
  const WheelModel<double> model = MakeWheelModel(p);
  const double tau[2] = {6.0, 4.0};
  for (int k = 0; k < 1000; ++k) plant.Advance(tau, model);
  double before[kStateSize], after[kStateSize];
  plant.Read(before);
  ASSERT_GT(std::hypot(before[kX], before[kY]), 0.05) << "the platform moves before the event";
  plant.ScaleLoad(1.5);
  plant.Advance(tau, model);
  plant.Read(after);
  // One 1 ms period at under 1 m/s moves P0 by under 1 mm.
  EXPECT_LT(std::hypot(after[kX] - before[kX], after[kY] - before[kY]), 1e-3);
  EXPECT_NEAR(after[kPhi], before[kPhi], 1e-3);
  EXPECT_NEAR(after[kOmega1], before[kOmega1], 0.05 * std::abs(before[kOmega1]) + 0.01);
  for (int k = 0; k < 500; ++k) plant.Advance(tau, model);
  // The wheels carry the static split of the heavier platform (the reaction
  // torque moves (tau_1 + tau_2) / (2 d_c) onto a caster, as on ice).
  PlatformParams heavier = p;
  heavier.m_c *= 1.5, heavier.I_zzc *= 1.5;
  const double expected = StaticWheelLoad(heavier, 0) - (tau[0] + tau[1]) / (2.0 * p.contact.caster_distance);
  EXPECT_NEAR(plant.Contact(0).normal, expected, 0.05 * StaticWheelLoad(heavier, 0));
}

// The paper's run on ice with the pose from odometry: the commanded
// traction exceeds what the tyres can carry, they slip, and the odometry,
// which only counts wheel turns, drifts from the truth, more as the run
// goes on; the controller tracks its own belief better than the truth.
TEST_F(ContactTest, OnIceOdometryDriftsAndTheTrueErrorExceedsTheSeenOne) {
  Scenario sc = Paper();
  sc.contact.engine = PlantEngine::kMujoco;
  sc.simulation.pose = PoseSource::kOdometry;
  sc.plant.contact.tyre_friction = {0.1, 0.1};
  sc.simulation.duration = 10.0;
  const Traced r = RunOf(sc);
  EXPECT_GT(r.result.metrics.traction_peak, 1.0);
  EXPECT_GT(r.result.metrics.odometry_drift, 0.01);
  double slip = 0.0;
  for (const ContactRow& c : r.contact) slip = std::max({slip, std::abs(c.slip[0]), std::abs(c.slip[1])});
  EXPECT_GT(slip, 0.1);
  const std::size_t n = r.contact.size();
  ASSERT_GT(n, 1000u);
  EXPECT_GT(r.contact[n - 1].drift, r.contact[n / 10].drift);
  double seen = 0.0, truth = 0.0;
  for (std::size_t k = n / 2; k < n; ++k) {
    seen += r.log[k][12] * r.log[k][12] + r.log[k][13] * r.log[k][13];
    truth += r.contact[k].e_true[0] * r.contact[k].e_true[0] + r.contact[k].e_true[1] * r.contact[k].e_true[1];
  }
  EXPECT_GT(truth, 4.0 * seen);
}

// Members run in parallel, one model and data each: the results do not
// depend on the thread count.
TEST_F(ContactTest, MembersDoNotDependOnTheThreadCount) {
  Scenario sc = Paper();
  sc.contact.engine = PlantEngine::kMujoco;
  sc.simulation.duration = 1.0;
  sc.ensemble.size = 3;
  sc.ensemble.box.ranges["contact.tyre_friction"] = Range{0.3, 1.0};
  const std::vector<EnsembleMember> members = DrawEnsemble(sc.plant, sc.ensemble);
  ASSERT_EQ(members.size(), 3u);
  EXPECT_NE(members[0].plant.contact.tyre_friction[0], members[1].plant.contact.tyre_friction[0]);
  const auto one = EvaluateEnsemble(sc, members, 1), two = EvaluateEnsemble(sc, members, 2);
  for (std::size_t i = 0; i < members.size(); ++i) {
    EXPECT_EQ(one[i].tail_rms, two[i].tail_rms) << i;
    EXPECT_EQ(one[i].traction_peak, two[i].traction_peak) << i;
  }
  // Each member's own run is the one RunScenario gives it.
  const RunResult alone = RunScenario(sc, &members[1].plant, members[1].noise_seed);
  EXPECT_EQ(alone.metrics.tail_rms, one[1].tail_rms);
}

std::string LoadError(const std::vector<std::string>& sets, const std::string& scenario = "paper-infinity") {
  app::ScenarioRequest request;
  request.scenario = scenario;
  request.sets = sets;
  try {
    app::LoadScenario(request);
  } catch (const app::InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST_F(ContactTest, BadInputIsOneLineThatSaysWhatIsAllowed) {
  EXPECT_NE(LoadError({"plant.contact.tyre_grip=1"}).find("plant.contact.tyre_grip"), std::string::npos);
  EXPECT_NE(LoadError({"plant.engine=bullet"}).find("must be one of reduced, mujoco"), std::string::npos);
  EXPECT_NE(LoadError({"terrain.slope=5"}).find("needs plant.engine: mujoco"), std::string::npos);
  EXPECT_NE(LoadError({"plant.engine=mujoco", "plant.mujoco.timestep=0.0003"}).find("does not divide"),
            std::string::npos);
  EXPECT_NE(LoadError({"plant.engine=mujoco", "plant.mujoco.integrator=implicitfast"}).find("no implicitfast"),
            std::string::npos);
  EXPECT_NE(LoadError({"plant.engine=mujoco", "plant.contact.tyre_friction=[-1, 1]"}).find("contact.tyre_friction"),
            std::string::npos);
  // A user's model: MuJoCo's own message for a file it cannot load, and the
  // joint that is not in a file it can.
  const fs::path dir = fs::temp_directory_path() / ("asmc_contact_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path broken = dir / "broken.xml", robot = dir / "robot.xml";
  std::ofstream(broken) << "<mujoco><worldbody><body name=\"chassis\"></worldbody></mujoco>\n";
  std::ofstream(robot) << R"(<mujoco><worldbody><body name="chassis" pos="0 0 0.1"><freejoint/>
    <geom type="box" size="0.2 0.1 0.05" mass="10"/>
    <body name="w1" pos="0 -0.15 0"><joint name="right" type="hinge" axis="0 1 0"/>
    <geom type="sphere" size="0.1" mass="1"/></body>
    <body name="w2" pos="0 0.15 0"><joint name="left" type="hinge" axis="0 1 0"/>
    <geom type="sphere" size="0.1" mass="1"/></body></body></worldbody></mujoco>)";
  const std::string load = LoadError({"plant.engine=mujoco", "plant.mjcf=" + broken.string()});
  EXPECT_NE(load.find("MuJoCo cannot load"), std::string::npos) << load;
  EXPECT_NE(load.find("XML"), std::string::npos) << "MuJoCo's own message: " << load;
  const std::string joint = LoadError({"plant.engine=mujoco", "plant.mjcf=" + robot.string()});
  EXPECT_NE(joint.find("no joint 'wheel1'"), std::string::npos) << joint;
  EXPECT_EQ(LoadError({"plant.engine=mujoco", "plant.mjcf=" + robot.string(), "plant.mjcf_wheels=[right, left]"}),
            "(accepted)");
  EXPECT_NE(LoadError({"plant.mjcf=" + robot.string()}).find("needs plant.engine: mujoco"), std::string::npos);
  for (const std::string& e : {load, joint}) EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  fs::remove_all(dir);
}

// A user's model runs as it is: the platform above, driven by the paper's
// controller, tracks the lemniscate (its own masses, not plant.*).
TEST_F(ContactTest, AUsersModelRunsWithItsNamedJoints) {
  const fs::path dir = fs::temp_directory_path() / ("asmc_contact_model_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path robot = dir / "robot.xml";
  std::ofstream(robot) << R"(<mujoco><option cone="elliptic"/><worldbody>
    <geom type="plane" size="50 50 0.1"/>
    <body name="base" pos="0 0 0.1"><freejoint/>
    <geom type="box" size="0.2 0.1 0.02" mass="94"/>
    <geom type="sphere" size="0.02" pos="0.3 0 -0.078" mass="0" condim="1" priority="1"/>
    <geom type="sphere" size="0.02" pos="-0.3 0 -0.078" mass="0" condim="1" priority="1"/>
    <body name="w1" pos="0 -0.15 0"><joint name="right" type="hinge" axis="0 1 0" armature="0.1"/>
    <geom type="sphere" size="0.1" mass="5" priority="2"/></body>
    <body name="w2" pos="0 0.15 0"><joint name="left" type="hinge" axis="0 1 0" armature="0.1"/>
    <geom type="sphere" size="0.1" mass="5" priority="2"/></body></body></worldbody></mujoco>)";
  app::ScenarioRequest request;
  request.sets = {"plant.engine=mujoco", "plant.mjcf=" + robot.string(), "plant.mjcf_wheels=[right, left]",
                  "plant.mjcf_chassis=base", "simulation.duration=10", "controller.switching=sat",
                  "controller.width=0.05"};
  const Scenario sc = app::LoadScenario(request).scenario;
  const RunResult r = RunScenario(sc);
  EXPECT_FALSE(r.metrics.diverged) << r.metrics.divergence_reason;
  EXPECT_LT(r.metrics.tail_rms, 0.02);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace asmc
