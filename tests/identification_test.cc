// Identification: the differentiator, recovery of a known plant from logs
// made with it (noise-free to 1e-6, noisy within three standard errors and
// 5 %), rank deficiency reported without a crash, and unexcited input refused.

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <cmath>
#include <numbers>

#include "core/log_recorder.h"
#include "core/plant_registry.h"
#include "identification/differentiator.h"
#include "identification/evidence.h"
#include "identification/identify.h"
#include "identification/prediction.h"
#include "identification/residuals.h"
#include "identification/wheel_step.h"

namespace asmc::ident {
namespace {

// The smooth Coulomb law on a Jet (what output error differentiates): its
// value is tanh to a few ulp and its derivatives are (1 - tanh^2) x', the
// chain rule, at every speed from the layer to far beyond it.
TEST(IdentifyTest, TheSmoothSignOfAJetIsTanhWithItsDerivative) {
  using J = ceres::Jet<double, 2>;
  for (double x : {-30.0, -3.0, -0.7, -0.3, -1e-9, 0.0, 1e-9, 0.2, 0.624, 0.626, 1.5, 19.9, 25.0}) {
    J in(x, 0);
    in.v[1] = -2.5;  // a second derivative direction, scaled
    const J out = SmoothSign(in);
    const double t = std::tanh(x);
    EXPECT_NEAR(out.a, t, 4e-16 * std::max(1.0, std::abs(t))) << x;
    EXPECT_NEAR(out.v[0], 1.0 - t * t, 1e-15) << x;
    EXPECT_NEAR(out.v[1], -2.5 * (1.0 - t * t), 3e-15) << x;
    // Against a central difference of the value itself.
    const double h = 1e-6;
    const double fd = (SmoothSign(J(x + h)).a - SmoothSign(J(x - h)).a) / (2 * h);
    EXPECT_NEAR(out.v[0], fd, 1e-8) << x;
  }
}

TEST(DifferentiatorTest, ExactForPolynomialsUpToTheOrderIncludingTheEnds) {
  const double dt = 0.01;
  std::vector<double> y(200), dy(200);
  for (int k = 0; k < 200; ++k) {
    const double t = k * dt;
    y[k] = 1.0 - 2.0 * t + 0.5 * t * t - 0.3 * t * t * t;
    dy[k] = -2.0 + t - 0.9 * t * t;
  }
  const std::vector<double> d = SmoothDerivative(y, dt, {21, 3});
  for (int k = 0; k < 200; ++k) EXPECT_NEAR(d[k], dy[k], 1e-9) << k;
  const std::vector<double> v = SmoothValue(y, {21, 3});
  for (int k = 0; k < 200; ++k) EXPECT_NEAR(v[k], y[k], 1e-10);
}

TEST(DifferentiatorTest, ZeroPhaseOnASine) {
  const double dt = 1e-3, f = 2.0;
  std::vector<double> y(3000);
  for (int k = 0; k < 3000; ++k) y[k] = std::sin(2 * std::numbers::pi * f * k * dt);
  const std::vector<double> d = SmoothDerivative(y, dt, {31, 3});
  for (int k = 100; k < 2900; k += 37)
    EXPECT_NEAR(d[k], 2 * std::numbers::pi * f * std::cos(2 * std::numbers::pi * f * k * dt), 1e-4);
  EXPECT_THROW(SmoothDerivative(y, dt, {20, 3}), std::invalid_argument);
  EXPECT_THROW(SmoothDerivative(std::vector<double>(5, 0.0), dt, {21, 3}), std::invalid_argument);
}

PlatformParams TruePlant() {
  PlatformParams p = PaperUpperPlatform();
  p.F_v = {0.5, 0.7};
  p.F_s = {1.0, 1.3};
  p.SetCoulombWidth(0.01);  // the law the fit uses, so a noise-free log is matched exactly
  return p;
}

WheelLog ToWheelLog(const std::vector<LogSample>& rec, double dt) {
  WheelLog log;
  log.name = "synthetic";
  log.dt = dt;
  for (const LogSample& s : rec) {
    log.t.push_back(s.t);
    for (int i = 0; i < 2; ++i) {
      log.omega[i].push_back(s.omega[i]);
      log.tau[i].push_back(s.tau[i]);
    }
  }
  return log;
}

WheelLog Record(const RecordOptions& o, const PlatformParams& p = TruePlant()) {
  return ToWheelLog(RecordOpenLoop(MakeWheelModel(p), o, InitialState{}), 1.0 / o.sample_rate);
}

/// Multisine record options: `duration` s at `rate` Hz, speed noise, seed.
RecordOptions Multisine(double duration, double rate, double speed_noise, std::uint64_t seed = 1) {
  RecordOptions rec;
  rec.duration = duration;
  rec.sample_rate = rate;
  rec.speed_noise = speed_noise;
  rec.seed = seed;
  return rec;
}

IdentOptions BaseOptions() {
  IdentOptions o;
  PlatformParams start = PaperNominalPlatform();  // Table 1, no friction: far from the truth
  o.params = DefaultParams(start, Parametrisation::kBase);
  return o;
}

// Identification's parameter list is the registry's: each name resolves,
// its unit is the registry's, and the vector read from a plant, written
// back name by name, gives the same wheel model.
TEST(ParameterListTest, EveryNameIsARegistryParameterAndTheVectorRoundTrips) {
  const PlatformParams truth = TruePlant();
  const auto theta = ThetaOf(truth);
  for (int p = 0; p < kParamCount; ++p) {
    int wheel = -1;
    const PlantParameter* entry = FindPlantParameter(kParamNames[p], &wheel);
    ASSERT_NE(entry, nullptr) << kParamNames[p];
    EXPECT_EQ(ParamUnit(p), entry->unit) << kParamNames[p];
    EXPECT_EQ(entry->Name(wheel), kParamNames[p]);
    EXPECT_EQ(ParamIndex(kParamNames[p]), p);
  }
  EXPECT_EQ(ParamIndex("h11"), -1);
  const WheelInertia<double> h = ReducedInertia(truth);
  EXPECT_DOUBLE_EQ(theta[kHsum], h.h11 + h.h12);
  EXPECT_DOUBLE_EQ(theta[kHdiff], h.h11 - h.h12);
  EXPECT_DOUBLE_EQ(theta[kMca], truth.m_c * truth.a);
  EXPECT_DOUBLE_EQ(theta[kFs2], 1.3);

  // Base parametrisation written into a plant with other values.
  PlatformParams other = PaperNominalPlatform();
  other.SetCoulombWidth(0.01);
  for (int p = 0; p < kParamCount; ++p)
    if (UsedBy(Parametrisation::kBase, p) && p > kMca) {
      ASSERT_TRUE(SetNamedParameter(other, kParamNames[p], theta[p]));
    }
  ASSERT_TRUE(SetNamedParameter(other, "H_sum", theta[kHsum]));
  ASSERT_TRUE(SetNamedParameter(other, "H_diff", theta[kHdiff]));
  ASSERT_TRUE(SetNamedParameter(other, "mca", theta[kMca]));
  const WheelInertia<double> g = ReducedInertia(other);
  EXPECT_NEAR(g.h11, h.h11, 1e-12);
  EXPECT_NEAR(g.h12, h.h12, 1e-12);
  const auto again = ThetaOf(other);
  for (int p = 0; p < kParamCount; ++p)
    if (UsedBy(Parametrisation::kBase, p)) {
      EXPECT_NEAR(again[p], theta[p], 1e-12) << kParamNames[p];
    }
  // Setting one eigenvalue of H keeps the other.
  ASSERT_TRUE(SetNamedParameter(other, "H_sum", 2.0 * theta[kHsum]));
  EXPECT_NEAR(ThetaOf(other)[kHdiff], theta[kHdiff], 1e-12);
  EXPECT_NEAR(ThetaOf(other)[kHsum], 2.0 * theta[kHsum], 1e-12);
  EXPECT_FALSE(SetNamedParameter(other, "F_v", 1.0));  // a pair needs its wheel
  EXPECT_FALSE(SetNamedParameter(other, "H_mean", 1.0));
}

TEST(IdentifyTest, NoiseFreeLogRecoversTheBaseParametersTo1e6) {
  RecordOptions rec;
  rec.duration = 20.0;
  rec.sample_rate = 500.0;
  const WheelLog log = Record(rec);
  IdentOptions o = BaseOptions();
  o.substeps = rec.substeps;  // integrate as the log was made, so the model matches exactly
  const IdentResult r = Identify({log}, o);
  const auto truth = ThetaOf(TruePlant());
  ASSERT_FALSE(r.rank_deficient);
  for (int p : r.free) EXPECT_NEAR(r.theta[p] / truth[p], 1.0, 1e-6) << kParamNames[p];
  EXPECT_EQ(r.free.size(), 6u);
  // Equation error alone is close but limited by the differentiator.
  for (int p : r.free) EXPECT_NEAR(r.ee_theta[p] / truth[p], 1.0, 0.05) << kParamNames[p];
  EXPECT_LT(r.sigma, 1e-6);
}

// A PRBS input is +-A on each wheel, its sign held for 1 / (2 f_max), the
// wheels independent and each sign about as often as the other; a noise-free
// log driven by it identifies the plant.
TEST(IdentifyTest, APrbsInputIsBinaryHeldAndIdentifiesThePlant) {
  RecordOptions rec;
  rec.excitation = ExcitationType::kPrbs;
  rec.amplitude = 15.0;
  rec.f_max = 2.0;  // held 0.25 s
  rec.duration = 20.0;
  rec.sample_rate = 500.0;
  int positive[2] = {0, 0}, same = 0;
  const int intervals = 400;
  for (int n = 0; n < intervals; ++n) {
    double first[2];
    for (int i = 0; i < 2; ++i) {
      first[i] = ExcitationTorque(rec, i, 0.25 * n);
      EXPECT_EQ(std::abs(first[i]), 15.0);
      for (double f : {0.3, 0.7, 0.999}) EXPECT_EQ(ExcitationTorque(rec, i, 0.25 * (n + f)), first[i]);
      positive[i] += first[i] > 0.0;
    }
    same += first[0] == first[1];
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(positive[i], 0.4 * intervals);
    EXPECT_LT(positive[i], 0.6 * intervals);
  }
  EXPECT_GT(same, 0.4 * intervals);
  EXPECT_LT(same, 0.6 * intervals);
  IdentOptions o = BaseOptions();
  o.substeps = rec.substeps;
  const IdentResult r = Identify({Record(rec)}, o);
  const auto truth = ThetaOf(TruePlant());
  for (int p : r.free) EXPECT_NEAR(r.theta[p] / truth[p], 1.0, 1e-4) << kParamNames[p];
}

TEST(IdentifyTest, NoisyQuantisedLogWithinThreeStandardErrorsAndFivePercent) {
  RecordOptions rec;
  rec.duration = 30.0;
  rec.sample_rate = 500.0;
  rec.encoder_counts = 4096;
  rec.speed_noise = 0.02;
  rec.speed_quantum = 0.005;
  rec.torque_noise = 0.05;
  rec.seed = 3;
  const WheelLog log = Record(rec);
  const IdentResult r = Identify({log}, BaseOptions());
  ASSERT_TRUE(r.has_covariance);
  const auto truth = ThetaOf(TruePlant());
  for (std::size_t a = 0; a < r.free.size(); ++a) {
    const int p = r.free[a];
    EXPECT_LT(std::abs(r.theta[p] - truth[p]), 3.0 * r.std_error[a])
        << kParamNames[p] << " se " << r.std_error[a];
    EXPECT_LT(std::abs(r.theta[p] - truth[p]), 0.05 * std::abs(truth[p])) << kParamNames[p];
    EXPECT_GT(r.std_error[a], 0.0);
  }
  EXPECT_NEAR(r.sigma, 0.02, 0.004);  // the speed noise, seen through the fit
  EXPECT_NEAR(r.correlation(0, 0), 1.0, 1e-12);
}

TEST(IdentifyTest, PhysicalWithEveryInertiaFreeIsReportedRankDeficient) {
  RecordOptions rec;
  rec.duration = 10.0;
  rec.sample_rate = 500.0;
  const WheelLog log = Record(rec);
  IdentOptions o;
  o.mode = Parametrisation::kPhysical;
  o.params = DefaultParams(PaperNominalPlatform(), Parametrisation::kPhysical);
  o.params[kIyy].fixed = false;  // m_c, I_zzc, I_yy all free: 3 unknowns, 2 combinations
  o.method = Method::kEquationError;
  IdentResult r;
  ASSERT_NO_THROW(r = Identify({log}, o));
  EXPECT_TRUE(r.rank_deficient);
  EXPECT_FALSE(r.has_covariance);
  bool named = false;
  for (const auto& n : r.notes)
    named = named || (n.find("m_c") != std::string::npos && n.find("I_yy") != std::string::npos);
  EXPECT_TRUE(named);

  // With I_yy fixed at its true value, m_c and I_zzc are determined.
  o.params[kIyy] = ParamSpec{TruePlant().I_yy, true};
  o.method = Method::kBoth;
  const IdentResult fixed = Identify({log}, o);
  EXPECT_FALSE(fixed.rank_deficient);
  EXPECT_NEAR(fixed.theta[kMc] / 188.0, 1.0, 1e-5);
  EXPECT_NEAR(fixed.theta[kIzzc] / 13.218, 1.0, 1e-5);

  // A Gaussian prior on I_yy also resolves it, and the estimate follows the prior.
  o.params[kIyy] = ParamSpec{0.2, false, 1e-9, 10.0, true, 0.278, 0.001};
  const IdentResult prior = Identify({log}, o);
  EXPECT_FALSE(prior.rank_deficient);
  EXPECT_TRUE(prior.has_covariance);
  EXPECT_NEAR(prior.theta[kIyy], 0.278, 0.003);
}

// What no fit can use is refused before any fit, naming what is missing:
// a steady state (constant speeds), no torque at all, and speeds that ramp
// at a constant rate (the acceleration's regressor is then a constant, like
// the Coulomb level's, and the two cannot be told apart).
TEST(IdentifyTest, LogsWithoutExcitationAreRefusedNamingWhatIsMissing) {
  auto make = [](auto omega, auto tau) {
    WheelLog log;
    log.name = "log";
    log.dt = 0.01;
    for (int k = 0; k < 500; ++k) {
      const double t = k * 0.01;
      log.t.push_back(t);
      for (int i = 0; i < 2; ++i) {
        log.omega[i].push_back(omega(i, t));
        log.tau[i].push_back(tau(i, t));
      }
    }
    return log;
  };
  auto refusal = [](const WheelLog& log) {
    try {
      Identify({log}, BaseOptions());
    } catch (const NotExcitedError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  const std::string steady =
      refusal(make([](int i, double) { return i ? 2.0 : 3.0; }, [](int i, double) { return i ? 2.4 : 2.5; }));
  EXPECT_NE(steady.find("the speed columns omega1 and omega2 are constant"), std::string::npos) << steady;
  const std::string no_torque = refusal(
      make([](int i, double t) { return (i + 1) * std::exp(-t); }, [](int, double) { return 0.0; }));
  EXPECT_NE(no_torque.find("the torque columns tau1 and tau2 are zero"), std::string::npos) << no_torque;
  const std::string ramp = refusal(make([](int i, double t) { return 1.0 + i + 0.5 * t; },
                                        [](int i, double t) { return std::sin((3.0 - i) * t); }));
  EXPECT_NE(ramp.find("does not excite every parameter"), std::string::npos) << ramp;
  EXPECT_NE(ramp.find("H_sum"), std::string::npos) << ramp;
  EXPECT_NE(ramp.find("F_s1"), std::string::npos) << ramp;
}

TEST(IdentifyTest, BadOptionsAndTooFewSamples) {
  WheelLog tiny;
  tiny.dt = 0.01;
  tiny.name = "tiny";
  for (int k = 0; k < 3; ++k) {
    tiny.t.push_back(k * 0.01);
    for (int i = 0; i < 2; ++i) {
      tiny.omega[i].push_back(k);
      tiny.tau[i].push_back(1.0);
    }
  }
  IdentOptions o = BaseOptions();
  o.differentiator.window = 3;
  o.differentiator.order = 1;
  EXPECT_THROW(Identify({tiny}, o), std::invalid_argument);  // 3 samples, 6 parameters
  o = BaseOptions();
  o.params[kFv1].lo = 2.0;
  o.params[kFv1].hi = 1.0;
  EXPECT_NE(o.Validate().find("F_v1: lower bound 2 is above upper bound 1"), std::string::npos);
  o = BaseOptions();
  for (auto& p : o.params) p.fixed = true;
  EXPECT_THROW(Identify({tiny}, o), std::invalid_argument);
}

TEST(IdentifyTest, SimulatedFitOfTheTruthIsPerfect) {
  RecordOptions rec;
  rec.duration = 5.0;
  rec.sample_rate = 1000.0;
  rec.substeps = 1;
  const WheelLog log = Record(rec);
  const FitReport f = SimulateFit(log, ThetaOf(TruePlant()), Parametrisation::kBase, 0.1, 0.15, 0.01, 1);
  EXPECT_GT(f.fit_percent[0], 99.9999);
  EXPECT_LT(f.nrmse[1], 1e-6);
  PlatformParams wrong = TruePlant();
  wrong.F_v = {2.0, 2.0};
  const FitReport g = SimulateFit(log, ThetaOf(wrong), Parametrisation::kBase, 0.1, 0.15, 0.01, 1);
  EXPECT_LT(g.fit_percent[0], 90.0);
}

// k-step prediction from every sample: the true model predicts a noise-free
// log of itself exactly at every horizon, and beats persistence; a wrong
// model does worse; persistence is the plain held speed; and logs pool as
// sums, so the pooled score of a log with itself is that log's score.
TEST(PredictionTest, TruthPredictsExactlyAndBeatsPersistence) {
  RecordOptions rec;
  rec.duration = 4.0;
  rec.sample_rate = 200.0;
  rec.substeps = 1;
  const WheelLog log = Record(rec);
  const std::vector<int> horizons = {1, 5, 40};
  const auto truth = PredictAhead(log, ThetaOf(TruePlant()), Parametrisation::kBase, 0.1, 0.15, 0.01, 1, horizons);
  ASSERT_EQ(truth.size(), 3u);
  for (const auto& p : truth) {
    EXPECT_EQ(p.count, static_cast<long>(log.size()) - p.horizon);
    EXPECT_NEAR(p.seconds, p.horizon * log.dt, 1e-15);
    EXPECT_GT(p.FitPercent(), 99.9999) << p.horizon;
    EXPECT_LT(p.RmsError(), 1e-6);
    EXPECT_LT(p.PersistenceFitPercent(), p.FitPercent());
  }
  // Persistence loses more the further ahead it holds.
  EXPECT_GT(truth[0].PersistenceFitPercent(), truth[2].PersistenceFitPercent());
  // Persistence by hand for wheel 0 at k = 5.
  const std::size_t k = 5, n = log.size();
  double sse = 0.0, mean = 0.0, sst = 0.0;
  for (std::size_t t = k; t < n; ++t) mean += log.omega[0][t] / static_cast<double>(n - k);
  for (std::size_t t = k; t < n; ++t) {
    sse += std::pow(log.omega[0][t] - log.omega[0][t - k], 2);
    sst += std::pow(log.omega[0][t] - mean, 2);
  }
  EXPECT_NEAR(truth[1].PersistenceFitPercent(0), 100.0 * (1.0 - std::sqrt(sse / sst)), 1e-9);

  PlatformParams wrong = TruePlant();
  wrong.F_v = {2.0, 2.0};
  const auto bad = PredictAhead(log, ThetaOf(wrong), Parametrisation::kBase, 0.1, 0.15, 0.01, 1, horizons);
  EXPECT_LT(bad[2].FitPercent(), truth[2].FitPercent() - 1.0);
  EXPECT_LT(bad[2].FitPercent(), bad[0].FitPercent());  // errors grow with the horizon

  PredictionScore pooled;
  pooled.Add(bad[1]);
  pooled.Add(bad[1]);
  EXPECT_EQ(pooled.count, 2 * bad[1].count);
  EXPECT_NEAR(pooled.FitPercent(), bad[1].FitPercent(), 1e-12);
  EXPECT_NEAR(pooled.FitPercent(1), bad[1].FitPercent(1), 1e-12);

  // Started every third sample: a third of the predictions, still exact.
  const auto strided =
      PredictAhead(log, ThetaOf(TruePlant()), Parametrisation::kBase, 0.1, 0.15, 0.01, 1, horizons, 3);
  EXPECT_EQ(strided[1].count, static_cast<long>((n - 5 + 2) / 3));
  EXPECT_GT(strided[1].FitPercent(), 99.9999);

  // A horizon longer than the log scores nothing.
  const auto none = PredictAhead(log, ThetaOf(TruePlant()), Parametrisation::kBase, 0.1, 0.15, 0.01, 1,
                                 {static_cast<int>(n) + 3});
  EXPECT_EQ(none[0].count, 0);
}

TEST(PredictionTest, HorizonsInSamplesOrSeconds) {
  EXPECT_EQ(ParseHorizons("1,3,10", 0.1), (std::vector<int>{1, 3, 10}));
  EXPECT_EQ(ParseHorizons("10,1,3,3", 0.1), (std::vector<int>{1, 3, 10}));
  EXPECT_EQ(ParseHorizons("0.5s,1.5s", 0.1), (std::vector<int>{5, 15}));
  EXPECT_EQ(ParseHorizons("0.01s", 0.1), (std::vector<int>{1}));  // at least one sample
  for (const char* bad : {"", "0", "-1", "1.5", "abc", "1,,3", "3x", "0s", "nan"})
    EXPECT_THROW(ParseHorizons(bad, 0.1), std::invalid_argument) << bad;
}

// A parameter the held-out data cannot see is "not determined", whatever
// its standard error. Driving straight (equal torques, equal friction),
// the wheels keep equal speeds: the turning inertia H_diff and the
// coupling m_c a never act, so scaling them changes no prediction, while
// the forward inertia H_sum does.
TEST(EvidenceTest, StraightDrivingDeterminesForwardInertiaNotTurning) {
  PlatformParams truth = TruePlant();
  truth.F_v = {0.6, 0.6};
  truth.F_s = {1.1, 1.1};
  auto theta = ThetaOf(truth);
  theta[kMca] = 0.5;
  const WheelModel<double> m = ModelFromTheta(theta.data(), Parametrisation::kBase, 0.1, 0.15, 0.01);
  WheelLog straight;
  straight.name = "straight";
  straight.dt = 0.01;
  double w[2] = {0.0, 0.0};
  for (int k = 0; k < 400; ++k) {
    const double t = k * straight.dt;
    const double u = 3.0 + 2.0 * std::sin(2.1 * t) + 1.5 * std::sin(5.3 * t + 1.0);
    const double tau[2] = {u, u};
    straight.t.push_back(t);
    for (int i = 0; i < 2; ++i) {
      straight.omega[i].push_back(w[i]);
      straight.tau[i].push_back(tau[i]);
    }
    for (int s = 0; s < 4; ++s) WheelRk4(m, w, tau, straight.dt / 4);
  }
  ASSERT_EQ(straight.omega[0], straight.omega[1]);
  IdentResult r;
  r.theta = theta;
  r.free = {kHsum, kHdiff, kMca};
  r.has_covariance = true;
  r.std_error = {1e-3, 1e-3, 1e-3};
  r.covariance = Eigen::MatrixXd::Identity(3, 3) * 1e-6;
  IdentOptions o = BaseOptions();
  o.r = 0.1, o.b = 0.15, o.coulomb_width = 0.01;
  EvidenceOptions eo;
  eo.leave_one_out = false;
  const Evidence ev = AssessEvidence({straight}, {straight}, o, r, 4, 20, eo);
  ASSERT_EQ(ev.params.size(), 3u);
  EXPECT_GT(ev.base_fit, 99.9);  // the truth predicts its own log
  EXPECT_TRUE(ev.params[0].determined) << ev.params[0].fit_change;
  EXPECT_GT(ev.params[0].fit_change, 5.0);
  for (int a : {1, 2}) {
    EXPECT_FALSE(ev.params[a].determined) << kParamNames[ev.params[a].param];
    EXPECT_LT(ev.params[a].fit_change, 1e-9) << kParamNames[ev.params[a].param];
  }
  EXPECT_EQ(ev.folds, 0);
}

// Leave-one-log-out refits: one estimate per left-out log, the jackknife
// standard error of those, and the wider error carried into the
// covariance with the correlations kept.
TEST(EvidenceTest, LeaveOneLogOutSpreadIsTheJackknifeOfTheRefits) {
  std::vector<WheelLog> logs;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    RecordOptions rec;
    rec.duration = 8.0;
    rec.sample_rate = 200.0;
    rec.speed_noise = 0.05;
    rec.seed = seed;
    logs.push_back(Record(rec));
  }
  IdentOptions o = BaseOptions();
  o.method = Method::kEquationError;
  IdentResult r = Identify(logs, o);
  ASSERT_TRUE(r.has_covariance);
  EvidenceOptions eo;
  const Evidence ev = AssessEvidence(logs, logs, o, r, 1, 3, eo);
  EXPECT_EQ(ev.folds, 3);
  EXPECT_TRUE(ev.fold_notes.empty());
  const auto truth = ThetaOf(TruePlant());
  for (std::size_t a = 0; a < ev.params.size(); ++a) {
    const ParameterEvidence& p = ev.params[a];
    ASSERT_EQ(p.fold_estimates.size(), 3u);
    double mean = 0.0, ss = 0.0;
    for (double v : p.fold_estimates) mean += v / 3.0;
    for (double v : p.fold_estimates) ss += (v - mean) * (v - mean);
    EXPECT_NEAR(p.spread_se, std::sqrt(2.0 / 3.0 * ss), 1e-12);
    // The spread's interval is Student's t with 2 degrees of freedom (4.303).
    EXPECT_NEAR(SpreadScale(3), 4.303 / 1.959964, 1e-12);
    const double wider = std::max(p.local_se, p.spread_se * SpreadScale(3));
    if (p.held_refits)  // widened to hold every refit
      EXPECT_GT(p.used_se, wider);
    else
      EXPECT_EQ(p.used_se, wider);
    for (double v : p.fold_estimates) EXPECT_NEAR(v, truth[p.param], 0.1 * std::abs(truth[p.param]) + 0.05);
  }
  IdentResult wide = r;
  UseWiderErrors(ev, wide);
  for (std::size_t a = 0; a < ev.params.size(); ++a) {
    EXPECT_EQ(wide.std_error[a], ev.params[a].used_se);
    const auto i = static_cast<Eigen::Index>(a);
    EXPECT_NEAR(std::sqrt(wide.covariance(i, i)), r.std_error[a] * ev.params[a].used_se / ev.params[a].local_se,
                1e-9 * ev.params[a].used_se);
  }
}

// Refits that disagree with the estimate beyond its interval: three logs of
// one plant, refitted without each, against an estimate whose F_v1 is moved
// 0.3 N m s/rad away from where the data put it (a full fit that chose a
// minimum the refits do not reach). The interval is widened to hold every
// refit; F_v1, whose refits lie more than 10 % from it, is not determined;
// the rest are untouched by the rule.
TEST(EvidenceTest, RefitsBeyondTheReportedIntervalWidenItAndFarOnesMakeTheParameterNotDetermined) {
  std::vector<WheelLog> logs;
  for (std::uint64_t seed : {1u, 2u, 3u}) logs.push_back(Record(Multisine(8.0, 200.0, 0.02, seed)));
  IdentOptions o = BaseOptions();
  o.method = Method::kEquationError;
  const IdentResult r = Identify(logs, o);
  ASSERT_TRUE(r.has_covariance);
  IdentResult moved = r;
  moved.theta[kFv1] += 0.3;
  EvidenceOptions eo;
  eo.threshold_points = 0.0;  // the sensitivity check passes every parameter: only the refits decide
  const Evidence ev = AssessEvidence(logs, logs, o, moved, 1, 3, eo);
  for (const ParameterEvidence& p : ev.params) {
    ASSERT_EQ(p.fold_estimates.size(), 3u);
    int outside = 0;
    double furthest = 0.0;
    const double value = moved.theta[p.param];
    for (double f : p.fold_estimates) {
      outside += std::abs(f - value) > 1.96 * std::max(p.local_se, p.spread_se * SpreadScale(3));
      furthest = std::max(furthest, std::abs(f - value));
      EXPECT_LE(std::abs(f - value), 1.96 * p.used_se * (1 + 1e-12)) << kParamNames[p.param] << ": a refit outside";
    }
    EXPECT_EQ(p.folds_outside, outside) << kParamNames[p.param];
    EXPECT_EQ(p.held_refits, outside > 0) << kParamNames[p.param];
    EXPECT_DOUBLE_EQ(p.refit_disagreement, furthest / std::abs(value));
    EXPECT_EQ(p.determined, furthest <= kRefitTolerance * std::abs(value)) << kParamNames[p.param];
    if (p.param == kFv1) {
      EXPECT_EQ(p.folds_outside, 3);
      EXPECT_FALSE(p.determined);
    } else {
      EXPECT_EQ(p.folds_outside, 0) << kParamNames[p.param];
    }
  }
}

// One training log: its folds leave out each of kBlocks blocks, and each
// output-error refit also starts from the full fit's minima.
TEST(EvidenceTest, OneLogIsCutIntoBlocksAndItsRefitsStartFromTheFullMinima) {
  const WheelLog log = Record(Multisine(8.0, 200.0, 0.01));
  IdentOptions o = BaseOptions();
  o.method = Method::kBoth;
  o.extra_starts = 1;
  const IdentResult r = Identify({log}, o);
  const Evidence ev = AssessEvidence({log}, {log}, o, r, 1, 3, EvidenceOptions{});
  EXPECT_TRUE(ev.blocks);
  EXPECT_EQ(ev.folds, static_cast<int>(kBlocks));
  EXPECT_TRUE(ev.fold_notes.empty()) << ev.fold_notes.front();
  const auto truth = ThetaOf(TruePlant());
  for (const ParameterEvidence& p : ev.params) {
    ASSERT_EQ(p.fold_estimates.size(), kBlocks);
    for (double v : p.fold_estimates) EXPECT_NEAR(v, truth[p.param], 0.1 * std::abs(truth[p.param]) + 0.05);
  }
  // A refit with the full fit's minimum as a start lists that start.
  IdentOptions again = o;
  again.starts.push_back({"given", r.theta, {}});
  const IdentResult g = Identify({log}, again);
  EXPECT_TRUE(std::any_of(g.minima.begin(), g.minima.end(), [](const Minimum& m) { return m.start == "given"; }));
  EXPECT_LE(g.minima.front().cost, r.minima.front().cost * (1.0 + 1e-9));
}

// The output-error starts run on several cores; the estimate, the minima
// and their order do not depend on how many.
TEST(IdentifyTest, StartsFittedAtOnceGiveTheSameResultAsOneByOne) {
  const WheelLog log = Record(Multisine(6.0, 200.0, 0.02));
  IdentOptions o = BaseOptions();
  o.method = Method::kBoth;
  o.extra_starts = 3;
  o.start_threads = 1;
  const IdentResult one = Identify({log}, o);
  o.start_threads = 3;
  const IdentResult three = Identify({log}, o);
  EXPECT_EQ(one.theta, three.theta);
  ASSERT_EQ(one.minima.size(), 4u);
  ASSERT_EQ(one.minima.size(), three.minima.size());
  for (std::size_t k = 0; k < one.minima.size(); ++k) {
    EXPECT_EQ(one.minima[k].start, three.minima[k].start);
    EXPECT_EQ(one.minima[k].cost, three.minima[k].cost);
  }
}

// Freeing a parameter starts the larger fit from the optimum of the model
// with it fixed: the larger model never ends with a higher cost.
TEST(IdentifyTest, AFreedParameterStartsFromTheNestedOptimumAndNeverFitsWorse) {
  PlatformParams truth = TruePlant();
  truth.F_turn = 0.3;
  const WheelLog log = Record(Multisine(8.0, 200.0, 0.02), truth);
  IdentOptions o = BaseOptions();
  o.method = Method::kBoth;
  o.extra_starts = 1;
  o.params[kFturn].fixed = false;
  o.nested_fixed = {kFturn};
  const IdentResult r = Identify({log}, o);
  ASSERT_TRUE(std::isfinite(r.nested_cost));
  EXPECT_LE(r.minima.front().cost, r.nested_cost * (1.0 + 1e-9));
  EXPECT_TRUE(std::any_of(r.minima.begin(), r.minima.end(), [](const Minimum& m) {
    return m.start.find("the optimum with F_turn fixed") != std::string::npos;
  }));
  IdentOptions bad = BaseOptions();
  bad.nested_fixed = {kFturn};  // fixed here: it extends nothing
  EXPECT_NE(bad.Validate().find("nested_fixed"), std::string::npos);
}

// k-step prediction-error fitting recovers the truth from a log with a
// little speed noise (each segment starts from a measured, noisy speed, so
// more noise biases it), and on held-out data predicts h steps ahead at
// least as well as free-run output error does; its horizon is checked.
TEST(IdentifyTest, PredictionErrorFitRecoversTheTruthAndPredictsItsHorizon) {
  const WheelLog log = Record(Multisine(8.0, 200.0, 0.005));
  const WheelLog held = Record(Multisine(8.0, 200.0, 0.005, 7));
  IdentOptions o = BaseOptions();
  o.method = Method::kPredictionError;
  o.prediction_horizon = 10;
  const IdentResult r = Identify({log}, o);
  EXPECT_EQ(r.method, Method::kPredictionError);
  const auto truth = ThetaOf(TruePlant());
  for (int p : r.free) EXPECT_NEAR(r.theta[p], truth[p], 0.05 * std::abs(truth[p]) + 0.05) << kParamNames[p];
  IdentOptions free_run = BaseOptions();
  free_run.method = Method::kBoth;
  const IdentResult f = Identify({log}, free_run);
  auto predicted = [&](const IdentResult& x) {
    const FitReport fit = SimulateFit(held, x.theta, x.mode, o.r, o.b, o.coulomb_width, 1, 10 * held.dt);
    return fit.fit_percent[0] + fit.fit_percent[1];
  };
  EXPECT_GE(predicted(r), predicted(f) - 0.5);
  IdentOptions bad = o;
  bad.prediction_horizon = 0;
  EXPECT_NE(bad.Validate().find("prediction_horizon"), std::string::npos);
}

// Multi-start output error: every space-filling start on a clean log ends
// at the same minimum as the equation-error start; the best is listed
// first and no note claims disagreeing minima.
TEST(IdentifyTest, MultiStartOutputErrorFindsOneMinimumOnCleanData) {
  RecordOptions rec;
  rec.duration = 6.0;
  rec.sample_rate = 200.0;
  rec.speed_noise = 0.01;
  const WheelLog log = Record(rec);
  IdentOptions o = BaseOptions();
  o.method = Method::kBoth;
  o.extra_starts = 3;
  const IdentResult r = Identify({log}, o);
  ASSERT_EQ(r.minima.size(), 4u);
  EXPECT_EQ(r.distinct_minima, 1);
  for (const auto& m : r.minima) {
    EXPECT_FALSE(m.failed) << m.start;
    EXPECT_GE(m.cost, r.minima.front().cost);
    EXPECT_LT(m.max_se_distance, 0.1) << m.start;
  }
  for (int p : r.free) EXPECT_EQ(r.theta[p], r.minima.front().theta[p]);
  for (const auto& n : r.notes) EXPECT_EQ(n.find("do not pick between these minima"), std::string::npos) << n;
  IdentOptions bad = o;
  bad.extra_starts = -1;
  EXPECT_NE(bad.Validate().find("starts: must be a whole number"), std::string::npos);
}

// Skid-steer turning resistance, equal and opposite on the two wheels,
// recovered from a log that turns (the multisine drives the wheels apart).
TEST(IdentifyTest, TurningResistanceIsRecoveredWhereTheLogTurns) {
  PlatformParams truth = TruePlant();
  truth.F_turn = 0.8;
  RecordOptions rec;
  rec.duration = 20.0;
  rec.sample_rate = 500.0;
  rec.speed_noise = 0.005;
  const WheelLog log = Record(rec, truth);
  IdentOptions o = BaseOptions();
  o.method = Method::kEquationError;
  o.params[kFturn].fixed = false;
  const IdentResult r = Identify({log}, o);
  ASSERT_TRUE(r.has_covariance);
  const auto it = std::find(r.free.begin(), r.free.end(), kFturn);
  ASSERT_NE(it, r.free.end());
  const double se = r.std_error[static_cast<std::size_t>(it - r.free.begin())];
  EXPECT_NEAR(r.theta[kFturn], 0.8, std::max(3.0 * se, 0.04)) << "SE " << se;
  EXPECT_LT(se, 0.1);
  // Left fixed at 0, the fit of the same log is worse.
  IdentOptions without = BaseOptions();
  without.method = Method::kEquationError;
  EXPECT_GT(Identify({log}, without).sigma, 1.05 * r.sigma);
}


// Two minima within the cost tolerance but far apart in standard errors
// get the note; one far off in cost, one that agrees, and a failed start
// do not. Distinct minima are counted once each.
TEST(IdentifyTest, MinimaThatFitAlikeButDisagreeAreNoted) {
  IdentOptions o = BaseOptions();
  o.minima_cost_tolerance = 0.05;
  IdentResult r;
  r.free = {kHsum, kHdiff};
  r.has_covariance = true;
  r.std_error = {0.1, 0.2};
  auto minimum = [](const char* start, double cost, double hsum, double hdiff) {
    Minimum m;
    m.start = start;
    m.cost = cost;
    m.theta[kHsum] = hsum;
    m.theta[kHdiff] = hdiff;
    return m;
  };
  r.minima = {minimum("equation error", 100.0, 1.0, 3.0),
              minimum("space-filling 1", 100.0, 1.0, 3.0 + 1e-6),  // the same minimum
              minimum("space-filling 2", 103.0, 1.0, 3.9),         // 4.5 SE away, 3 % worse
              minimum("space-filling 3", 104.0, 1.1, 3.1),         // 1 SE away
              minimum("space-filling 4", 200.0, 5.0, 3.0)};        // far, and far worse
  Minimum failed;
  failed.start = "space-filling 5: output error failed";
  failed.failed = true;
  r.minima.push_back(failed);
  CompareMinima(o, r);
  EXPECT_EQ(r.distinct_minima, 4);
  EXPECT_NEAR(r.minima[2].max_se_distance, 4.5, 1e-9);
  EXPECT_NEAR(r.minima[3].max_se_distance, 1.0, 1e-9);
  EXPECT_NEAR(r.minima[4].max_se_distance, 40.0, 1e-9);
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("space-filling 2 start"), std::string::npos) << r.notes[0];
  EXPECT_NE(r.notes[0].find("do not pick between these minima"), std::string::npos) << r.notes[0];
  // A tighter tolerance leaves it out.
  o.minima_cost_tolerance = 0.01;
  r.notes.clear();
  CompareMinima(o, r);
  EXPECT_TRUE(r.notes.empty());
}

// The compressed equation error (11 residuals from the Gram matrix of the
// regressors) is the per-sample least-squares problem in another form: the
// same cost, gradient and J^T J at any parameter vector, in either
// parametrisation, with a small block (<= 8 free) and with the full one.
struct Evaluated {
  double cost = 0.0;
  std::vector<double> gradient;
  Eigen::MatrixXd jtj;
};

Evaluated EvaluateEquationError(bool compressed, const WheelLog& log, const std::array<std::vector<double>, 2>& wd,
                                const IdentOptions& o, const std::vector<int>& free,
                                const std::array<double, kParamCount>& theta) {
  const detail::Packing pack(theta, free);
  std::array<double, kParamCount> x = pack.Pack(theta);
  detail::ResidualSet set;  // before the problem: it holds the residuals' functors
  ceres::Problem problem;
  const std::vector<std::array<std::vector<double>, 2>> omega_dot = {wd};
  if (compressed)
    detail::AddEquationError(problem, x.data(), pack, {log}, omega_dot, o, 0.5, set);
  else
    detail::AddEquationErrorPerSample(problem, x.data(), pack, {log}, omega_dot, o, 0.5, set);
  EXPECT_EQ(set.data_residuals, static_cast<long>(2 * log.size()));
  Evaluated e;
  ceres::CRSMatrix crs;
  EXPECT_TRUE(problem.Evaluate(ceres::Problem::EvaluateOptions(), &e.cost, nullptr, &e.gradient, &crs));
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row)
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) J(row, crs.cols[k]) = crs.values[k];
  e.jtj = J.transpose() * J;
  e.gradient.resize(free.size());
  return e;
}

TEST(EquationErrorTest, CompressedBlockHasThePerSampleCostGradientAndInformation) {
  PlatformParams truth = TruePlant();
  truth.F_turn = 0.4;
  RecordOptions rec;
  rec.duration = 6.0;
  rec.sample_rate = 500.0;
  rec.speed_noise = 0.01;
  rec.torque_noise = 0.1;
  const WheelLog log = Record(rec, truth);
  IdentOptions o = BaseOptions();
  std::array<std::vector<double>, 2> wd;
  for (int i = 0; i < 2; ++i) wd[i] = SmoothDerivative(log.omega[i], log.dt, o.differentiator);
  for (Parametrisation mode : {Parametrisation::kBase, Parametrisation::kPhysical}) {
    o.mode = mode;
    o.params = DefaultParams(PaperNominalPlatform(), mode);
    o.params[kFturn].fixed = false;
    std::vector<int> few, all;
    for (int p = 0; p < kParamCount; ++p) {
      if (!UsedBy(mode, p)) continue;
      all.push_back(p);
      if (!o.params[p].fixed) few.push_back(p);
    }
    ASSERT_LE(few.size(), 8u);
    ASSERT_GT(all.size(), 8u);
    auto theta = ThetaOf(truth);
    for (int trial = 0; trial < 3; ++trial) {
      for (int p = 0; p < kParamCount; ++p) theta[p] *= 1.0 + 0.1 * std::sin(3.0 * p + trial);  // off the truth
      for (const std::vector<int>* free : {&few, &all}) {
        const Evaluated a = EvaluateEquationError(false, log, wd, o, *free, theta);
        const Evaluated b = EvaluateEquationError(true, log, wd, o, *free, theta);
        EXPECT_NEAR(b.cost / a.cost, 1.0, 1e-9) << "trial " << trial;
        const double gmax = Eigen::Map<const Eigen::VectorXd>(a.gradient.data(), a.gradient.size()).cwiseAbs().maxCoeff();
        for (std::size_t k = 0; k < free->size(); ++k)
          EXPECT_NEAR(b.gradient[k], a.gradient[k], 1e-8 * gmax) << kParamNames[(*free)[k]];
        ASSERT_EQ(a.jtj.rows(), b.jtj.rows());
        EXPECT_LT((b.jtj - a.jtj).cwiseAbs().maxCoeff(), 1e-9 * a.jtj.cwiseAbs().maxCoeff());
      }
    }
  }
}

// The covariance Identify reports is sigma^2 (J^T J)^-1 of the per-sample
// problem, as Ceres's own covariance computes it.
TEST(EquationErrorTest, CovarianceIsCeresCovarianceOfThePerSampleProblem) {
  RecordOptions rec;
  rec.duration = 10.0;
  rec.sample_rate = 500.0;
  rec.speed_noise = 0.02;
  rec.torque_noise = 0.1;
  const WheelLog log = Record(rec);
  IdentOptions o = BaseOptions();
  o.method = Method::kEquationError;
  const IdentResult r = Identify({log}, o);
  ASSERT_TRUE(r.has_covariance);
  std::array<std::vector<double>, 2> wd;
  for (int i = 0; i < 2; ++i) wd[i] = SmoothDerivative(log.omega[i], log.dt, o.differentiator);
  const detail::Packing pack(r.theta, r.free);
  std::array<double, kParamCount> x = pack.Pack(r.theta);
  detail::ResidualSet set;  // before the problem: it holds the residuals' functors
  ceres::Problem problem;
  detail::AddEquationErrorPerSample(problem, x.data(), pack, {log}, {wd}, o, 1.0, set);
  std::vector<int> padding;
  for (int a = pack.count; a < pack.block; ++a) padding.push_back(a);
  problem.SetManifold(x.data(), new ceres::SubsetManifold(pack.block, padding));
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance cov(co);
  const std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
  ASSERT_TRUE(cov.Compute(blocks, &problem));
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(pack.count, pack.count);
  ASSERT_TRUE(cov.GetCovarianceBlockInTangentSpace(x.data(), x.data(), c.data()));
  c *= r.sigma * r.sigma;
  for (int a = 0; a < pack.count; ++a)
    for (int b = 0; b < pack.count; ++b)
      EXPECT_NEAR(r.covariance(a, b), c(a, b), 1e-6 * std::sqrt(c(a, a) * c(b, b)))
          << kParamNames[r.free[a]] << ", " << kParamNames[r.free[b]];
}

// An optimum on a bound: the active-set solve holds the entry there and
// solves the rest, so the estimate is the fit with that entry fixed at the
// bound (a minimum of the bounded problem), not a point on the way to it.
// The entries friction starts on (0, their bound) whose optimum lies inside
// are released: output error from those start values recovers the truth.
TEST(IdentifyTest, AnOptimumOnABoundIsTheFitWithTheEntryHeldThere) {
  const WheelLog log = Record(Multisine(8.0, 200.0, 0.02));
  IdentOptions o = BaseOptions();
  o.method = Method::kBoth;
  o.params[kFv1].lo = o.params[kFv1].value = 0.6;  // above the truth 0.5: the data press F_v1 onto it
  const IdentResult r = Identify({log}, o);
  EXPECT_DOUBLE_EQ(r.theta[kFv1], 0.6);
  EXPECT_TRUE(std::any_of(r.notes.begin(), r.notes.end(),
                          [](const std::string& n) { return n.rfind("F_v1 sits at its bound", 0) == 0; }));
  IdentOptions held = o;
  held.params[kFv1].fixed = true;
  held.params[kFv1].value = 0.6;
  const IdentResult h = Identify({log}, held);
  EXPECT_NEAR(r.minima.front().cost / h.minima.front().cost, 1.0, 1e-10);
  for (int p : h.free) EXPECT_NEAR(r.theta[p] / h.theta[p], 1.0, 1e-6) << kParamNames[p];

  RecordOptions rec;
  rec.duration = 20.0;
  rec.sample_rate = 500.0;
  const WheelLog clean = Record(rec);
  IdentOptions from_zero = BaseOptions();  // no friction: every friction entry starts on its bound
  from_zero.method = Method::kOutputError;
  from_zero.substeps = rec.substeps;
  from_zero.params[kHsum].value = 0.8 * ThetaOf(TruePlant())[kHsum];
  from_zero.params[kHdiff].value = 1.2 * ThetaOf(TruePlant())[kHdiff];
  const IdentResult z = Identify({clean}, from_zero);
  const auto truth = ThetaOf(TruePlant());
  for (int p : z.free) EXPECT_NEAR(z.theta[p] / truth[p], 1.0, 1e-6) << kParamNames[p];
}

// A minimum resumed whole (GivenStart::states, its segment start speeds as
// well as its parameters) is where the solve begins: one iteration from it
// stays at its cost, while the same parameters with the segments started
// from the measured speeds end that iteration above it. States that do not match the
// log's segments are ignored, not misread.
TEST(IdentifyTest, AMinimumResumedWithItsSegmentStatesStartsAtItsCost) {
  const WheelLog log = Record(Multisine(8.0, 200.0, 0.05));
  IdentOptions o = BaseOptions();
  o.method = Method::kBoth;
  const IdentResult r = Identify({log}, o);
  const Minimum& best = r.minima.front();
  ASSERT_EQ(best.states.size(), 1u);
  EXPECT_EQ(best.states.front().size(), static_cast<std::size_t>(8.0 / o.segment_length));
  IdentOptions again = o;
  again.max_iterations = 1;
  again.starts.push_back({"resumed", r.theta, best.states});
  again.starts.push_back({"cold", r.theta, {}});
  again.starts.push_back({"mismatched", r.theta, {{{1.0, 2.0}}}});
  const IdentResult g = Identify({log}, again);
  auto cost_of = [&](const std::string& name) {
    for (const Minimum& m : g.minima)
      if (m.start == name) return m.cost;
    ADD_FAILURE() << name;
    return 0.0;
  };
  EXPECT_NEAR(cost_of("resumed") / best.cost, 1.0, 1e-9);
  EXPECT_GT(cost_of("cold"), best.cost * (1.0 + 1e-5));  // 1.8e-4 above it here
  EXPECT_DOUBLE_EQ(cost_of("mismatched"), cost_of("cold"));
}

// The linked shooting segments are differentiated by hand (Jets over the
// freed entries and the segment's own start speeds, the next start's
// Jacobian written directly): every column of the Jacobian, the next
// start's included, is the central difference of the residuals, for 3, 6
// and 8 free parameters (4, 6 and 8 lanes of the small block) and for 9
// (the full block).
TEST(OutputErrorTest, TheLinkedSegmentsJacobianIsTheCentralDifferenceOfTheResiduals) {
  PlatformParams truth = TruePlant();
  const std::vector<WheelLog> logs = {Record(Multisine(1.0, 100.0, 0.02), truth)};  // the residuals point into it
  IdentOptions o = BaseOptions();
  o.segment_length = 0.2;
  o.substeps = 2;
  auto theta = ThetaOf(truth);
  for (int p : {kHsum, kHdiff, kMca, kFv1, kFv2, kFs1, kFs2, kFturn, kOff1})
    theta[p] = theta[p] * 1.1 + 0.05;  // off the truth
  const std::vector<std::vector<int>> sets = {{kHsum, kHdiff, kFv1},
                                              {kHsum, kHdiff, kFv1, kFv2, kFs1, kFs2},
                                              {kHsum, kHdiff, kMca, kFv1, kFv2, kFs1, kFs2, kFturn},
                                              {kHsum, kHdiff, kMca, kFv1, kFv2, kFs1, kFs2, kFturn, kOff1}};
  for (const std::vector<int>& free : sets) {
    const detail::Packing pack(theta, free);
    std::array<double, kParamCount> x = pack.Pack(theta);
    detail::ResidualSet set;  // before the problem: it holds the residuals' functors
    std::deque<std::array<double, 2>> states;
    ceres::Problem problem;
    IdentOptions oe = o;
    oe.params[kFturn].fixed = false;
    detail::AddOutputError(problem, x.data(), pack, logs, oe, 0.5, states, set);
    ASSERT_EQ(states.size(), 5u);
    for (auto& s : states) s = {s[0] + 0.1, s[1] - 0.07};  // off the measured speeds too
    ceres::Problem::EvaluateOptions eo;
    eo.parameter_blocks.push_back(x.data());
    for (auto& s : states) eo.parameter_blocks.push_back(s.data());
    ceres::CRSMatrix crs;
    std::vector<double> base;
    ASSERT_TRUE(problem.Evaluate(eo, nullptr, &base, nullptr, &crs));
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int row = 0; row < crs.num_rows; ++row)
      for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) J(row, crs.cols[k]) = crs.values[k];
    ASSERT_EQ(crs.num_cols, pack.block + 10);
    std::vector<double*> entries;
    for (int a = 0; a < pack.count; ++a) entries.push_back(&x[static_cast<std::size_t>(a)]);
    for (auto& s : states)
      for (double& v : s) entries.push_back(&v);
    for (std::size_t c = 0; c < entries.size(); ++c) {
      const int col = c < static_cast<std::size_t>(pack.count) ? static_cast<int>(c)
                                                                : pack.block + static_cast<int>(c) - pack.count;
      double* v = entries[c];
      const double keep = *v, h = 1e-6 * std::max(1.0, std::abs(keep));
      std::vector<double> up, down;
      *v = keep + h;
      ASSERT_TRUE(problem.Evaluate(eo, nullptr, &up, nullptr, nullptr));
      *v = keep - h;
      ASSERT_TRUE(problem.Evaluate(eo, nullptr, &down, nullptr, nullptr));
      *v = keep;
      for (std::size_t row = 0; row < base.size(); ++row) {
        const double fd = (up[row] - down[row]) / (2 * h);
        EXPECT_NEAR(J(static_cast<long>(row), col), fd, 1e-6 * std::max(1.0, std::abs(fd)))
            << free.size() << " free, column " << col << ", row " << row;
      }
    }
  }
}

// The prediction-error cost is the 1..h-step-ahead prediction error: each
// segment starts from the measured speeds and is compared at the h samples
// after its start, through the next segment's start (the last segment, which
// takes the short tail, through the log's end), by the simulation itself.
TEST(OutputErrorTest, ThePredictionErrorIsTheOneToHStepAheadError) {
  const std::vector<WheelLog> logs = {Record(Multisine(1.0, 100.0, 0.02))};
  const WheelLog& log = logs.front();
  IdentOptions o = BaseOptions();
  o.method = Method::kPredictionError;
  o.prediction_horizon = 7;
  o.substeps = 2;
  auto theta = ThetaOf(TruePlant());
  theta[kHsum] *= 1.2;  // off the truth, so every step ahead has an error
  theta[kFs2] *= 0.7;
  const std::vector<int> free = {kHsum, kHdiff, kFv1, kFv2, kFs1, kFs2};
  const detail::Packing pack(theta, free);
  std::array<double, kParamCount> x = pack.Pack(theta);
  detail::ResidualSet set;  // before the problem: it holds the residuals' functors
  std::deque<std::array<double, 2>> states;
  ceres::Problem problem;
  detail::AddOutputError(problem, x.data(), pack, logs, o, 1.0, states, set);
  EXPECT_TRUE(states.empty());  // no shooting nodes: every segment starts from the measurement
  const std::size_t n = log.size();
  EXPECT_EQ(set.data_residuals, static_cast<long>(2 * (n - 1)));
  double cost = 0.0;
  ASSERT_TRUE(problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr));

  const WheelModel<double> m = ModelFromTheta(theta.data(), o.mode, o.r, o.b, o.coulomb_width);
  const int steps = std::max(o.substeps, StableSubsteps(theta, o.mode, o.r, o.b, o.coulomb_width, log.dt));
  std::vector<std::size_t> starts;
  for (std::size_t s = 0; s < n; s += 7) starts.push_back(s);
  if (n - starts.back() < 3) starts.pop_back();  // the short tail joins the segment before it
  double squares = 0.0;
  for (std::size_t j = 0; j < starts.size(); ++j) {
    const std::size_t last = j + 1 < starts.size() ? starts[j + 1] : n - 1;
    double w[2] = {log.omega[0][starts[j]], log.omega[1][starts[j]]};
    for (std::size_t k = starts[j]; k < last; ++k) {
      const double tau[2] = {log.tau[0][k], log.tau[1][k]};
      for (int s = 0; s < steps; ++s) WheelRk4(m, w, tau, log.dt / steps);
      for (int i = 0; i < 2; ++i) squares += std::pow(w[i] - log.omega[i][k + 1], 2);
    }
  }
  ASSERT_GT(squares, 0.0);
  EXPECT_NEAR(cost, 0.5 * squares, 1e-12 * squares);
}

}  // namespace
}  // namespace asmc::ident
