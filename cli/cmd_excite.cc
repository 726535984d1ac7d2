/// `asmc excite`: an open-loop wheel-torque input that makes a plant's
/// parameters identifiable (docs/identification.md, "Input design").
/// Candidate multisines, chirps and PRBS (bands, component counts, mean
/// torques, phases or bits) are simulated on the plant, each scored by the log-determinant
/// of the equation-error Fisher information of the base parameters (H_sum,
/// H_diff, F_v and F_s per wheel) in relative units; the best one within
/// the torque limit is written.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

#include "cli/commands.h"
#include "app/errors.h"
#include "app/file_io.h"
#include "app/params_io.h"
#include "core/dynamics.h"
#include "core/format.h"
#include "core/log_recorder.h"

namespace asmc::app {
namespace {

constexpr const char* kExciteParams[] = {"H_sum", "H_diff", "F_v1", "F_v2", "F_s1", "F_s2"};
constexpr int kExciteCount = 6;

/// The equation-error regressor of the base parameters on a noise-free
/// simulated log: tau_i = (Hs (w1' + w2') +- Hd (w1' - w2')) / 2 + F_v,i w_i
/// + F_s,i level_i(w_i); columns scaled by the parameters' values (relative
/// sensitivities), rows by 1 / sigma. Returns log det of J^T J / rows.
double LogDetInformation(const std::vector<LogSample>& log, const WheelModel<double>& m, double dt,
                         Eigen::MatrixXd* info) {
  const double value[kExciteCount] = {m.h11 + m.h12, m.h11 - m.h12, m.fv[0], m.fv[1], m.fs[0], m.fs[1]};
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(kExciteCount, kExciteCount);
  long rows = 0;
  for (std::size_t k = 1; k + 1 < log.size(); ++k) {
    double wd[2], w[2];
    for (int i = 0; i < 2; ++i) {
      wd[i] = (log[k + 1].omega[i] - log[k - 1].omega[i]) / (2.0 * dt);
      w[i] = log[k].omega[i];
    }
    for (int i = 0; i < 2; ++i) {
      Eigen::Matrix<double, kExciteCount, 1> row = Eigen::Matrix<double, kExciteCount, 1>::Zero();
      row(0) = 0.5 * (wd[0] + wd[1]);
      row(1) = (i == 0 ? 0.5 : -0.5) * (wd[0] - wd[1]);
      row(2 + i) = w[i];
      row(4 + i) = std::tanh(w[i] / 0.01);
      for (int p = 0; p < kExciteCount; ++p) row(p) *= std::max(std::abs(value[p]), 1e-3);
      F += row * row.transpose();
      ++rows;
    }
  }
  F /= static_cast<double>(std::max(1L, rows));
  if (info) *info = F;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(F);
  double logdet = 0.0;
  for (int p = 0; p < kExciteCount; ++p) {
    const double d = ldlt.vectorD()(p);
    if (!(d > 0.0)) return -std::numeric_limits<double>::infinity();
    logdet += std::log(d);
  }
  return logdet;
}

/// The largest |torque| of an input, offsets included.
double PeakTorque(const std::vector<LogSample>& log) {
  double peak = 0.0;
  for (const LogSample& s : log) peak = std::max({peak, std::abs(s.tau[0]), std::abs(s.tau[1])});
  return peak;
}

struct Design {
  RecordOptions record;
  double logdet = -std::numeric_limits<double>::infinity();
  std::string text;
};

std::string Describe(const RecordOptions& r) {
  std::ostringstream os;
  if (r.excitation == ExcitationType::kPrbs)
    os << "prbs, sign held " << FormatNumber(1.0 / (2.0 * r.f_max), 3) << " s, bits " << r.seed;
  else
    os << NameOf(kExcitationTypeNames, r.excitation) << " " << FormatNumber(r.f_min) << "-" << FormatNumber(r.f_max)
       << " Hz";
  if (r.excitation == ExcitationType::kMultisine) os << ", " << r.components << " components, phases " << r.seed;
  // (+ 0.0: a mean of -0 prints as 0)
  os << ", amplitude " << FormatNumber(r.amplitude, 4) << " N m, mean torques [" << FormatNumber(r.offset[0] + 0.0, 3)
     << ", " << FormatNumber(r.offset[1] + 0.0, 3) << "] N m";
  return os.str();
}

}  // namespace

int RunExcite(const ExciteArgs& args) {
  if (args.out.empty()) throw InputError("--out: a path for the excitation CSV is required");
  std::vector<InputPath> inputs = ScenarioInputs(args.request);
  inputs.push_back({"--config", args.config});
  CheckOutputs({{"--out", args.out}, {"--scenario-out", args.scenario_out}}, inputs);
  if (!args.config.empty() && !args.request.plant_file.empty())
    throw InputError("--config: cannot be used with --plant; the robot is the config's or the file's");
  const LoadedScenario loaded = LoadScenario(args.request);
  Scenario sc = loaded.scenario;
  // The robot's limits: the flags, else an identified robot's (its torque
  // limit is the scenario's already: LoadScenario), else the config's.
  RobotLimits robot;
  if (!args.request.plant_file.empty()) {
    PlatformParams unused;
    ApplyParamsFile(args.request.plant_file, unused, nullptr, &robot);
  }
  if (!args.config.empty()) {
#ifdef ASMC_WITH_IDENTIFICATION
    sc.plant = ConfiguredRobot(args.config, sc.plant, &robot);
    // The scenario's limit is not this robot's.
    sc.simulation.torque_limit = robot.torque > 0.0 ? robot.torque : std::numeric_limits<double>::infinity();
#else
    throw InputError("--config: this asmc is built without identification, which reads the config");
#endif
  }
  const double limit = args.torque_limit > 0.0 ? args.torque_limit : sc.simulation.torque_limit;
  if (!std::isfinite(limit))
    throw InputError(args.config.empty() ? "--torque-limit: the scenario sets no torque limit "
                                           "(simulation.torque_limit); give the robot's limit [N m]"
                                         : "--torque-limit: " + args.config +
                                               " gives no torque_limit; give the robot's limit [N m] here or there");
  const double speed_limit = args.speed_limit > 0.0 ? args.speed_limit : robot.speed;
  const WheelModel<double> plant = MakeWheelModel(sc.plant);
  const double dt = 1.0 / args.rate;
  // The default recording input, scaled to the limit, is one of the candidates.
  RecordOptions base = sc.record;
  base.excitation = ExcitationType::kMultisine;
  base.duration = args.duration;
  base.sample_rate = args.rate;
  base.speed_noise = base.torque_noise = base.speed_quantum = base.encoder_counts = 0.0;
  // Within the input's band: a slow log cannot carry the scenario's top frequency.
  base.f_max = std::min(base.f_max, 0.4 * args.rate);
  base.f_min = std::min(base.f_min, 0.5 * base.f_max);
  // The scenario's own record input first: the reference the design beats.
  std::vector<RecordOptions> candidates = {base};
  candidates.front().offset[0] = candidates.front().offset[1] = 0.0;
  const double nyquist = 0.4 * args.rate;
  for (ExcitationType type : {ExcitationType::kMultisine, ExcitationType::kChirp, ExcitationType::kPrbs})
    for (double f_max : {0.5, 1.0, 2.0, 5.0, 10.0})
      for (double mean : {0.0, 0.25, -0.25})
        for (std::uint64_t seed : {1u, 2u, 3u}) {
          if (f_max > nyquist || (type == ExcitationType::kChirp && seed > 1)) continue;
          // A PRBS holds each sign for at least one sample.
          if (type == ExcitationType::kPrbs && 2.0 * f_max > args.rate) continue;
          RecordOptions r = base;
          r.excitation = type;
          r.f_min = std::min(0.05, f_max / 10.0);
          r.f_max = f_max;
          r.seed = seed;
          r.offset[0] = mean;  // fractions of the limit until scaled
          r.offset[1] = -mean;
          candidates.push_back(r);
        }
  Design best, reference;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    RecordOptions r = candidates[c];
    // Scale: the peak of the unit input plus the mean torque within the limit.
    const double mean = r.offset[0];
    r.offset[0] = r.offset[1] = 0.0;
    r.amplitude = 1.0;
    const double unit_peak = PeakTorque(RecordOpenLoop(plant, r, sc.initial));
    if (!(unit_peak > 0.0)) continue;
    // The input at a fraction f of the torque limit, and its peak speed.
    auto at = [&](double f) {
      RecordOptions scaled = r;
      scaled.amplitude = f * (1.0 - std::abs(mean)) * limit / unit_peak;
      scaled.offset[0] = f * mean * limit;
      scaled.offset[1] = -f * mean * limit;
      return scaled;
    };
    auto peak_speed = [&](const std::vector<LogSample>& log) {
      double speed = 0.0;
      for (const LogSample& s : log) speed = std::max({speed, std::abs(s.omega[0]), std::abs(s.omega[1])});
      return speed;
    };
    r = at(1.0);
    std::vector<LogSample> log = RecordOpenLoop(plant, r, sc.initial);
    if (PeakTorque(log) > limit * (1.0 + 1e-9)) continue;
    if (speed_limit > 0.0 && peak_speed(log) > speed_limit) {
      // Over the speed limit at full torque: the largest fraction within it
      // (bisection; the speed grows with the input's scale).
      double lo = 0.0, hi = 1.0;
      for (int it = 0; it < 20; ++it) {
        const double mid = 0.5 * (lo + hi);
        (peak_speed(RecordOpenLoop(plant, at(mid), sc.initial)) <= speed_limit ? lo : hi) = mid;
      }
      if (!(lo > 0.0)) continue;
      r = at(lo);
      log = RecordOpenLoop(plant, r, sc.initial);
    }
    const double logdet = LogDetInformation(log, plant, dt, nullptr);
    if (c == 0) reference = {r, logdet, Describe(r)};
    if (c == 0 && !std::isfinite(logdet)) reference.logdet = -std::numeric_limits<double>::infinity();
    if (logdet > best.logdet) best = {r, logdet, Describe(r)};
  }
  if (!std::isfinite(best.logdet))
    throw InputError("excite: no candidate input excites every parameter within the torque limit of " +
                     FormatNumber(limit) + " N m" +
                     (speed_limit > 0.0 ? " and the speed limit of " + FormatNumber(speed_limit) + " rad/s" : ""));
  // The chosen input, and the scenario that records a log with it.
  const std::vector<LogSample> log = RecordOpenLoop(plant, best.record, sc.initial);
  Eigen::MatrixXd info;
  LogDetInformation(log, plant, dt, &info);
  std::ostringstream csv;
  csv.precision(9);
  csv << "t,tau1,tau2\n";
  for (const LogSample& s : log) csv << s.t << "," << s.tau[0] << "," << s.tau[1] << "\n";
  OutputTransaction outputs;
  WriteTextAtomically(args.out, csv.str());
  if (!args.scenario_out.empty()) {
    RecordOptions keep = sc.record;  // the sensor model of the scenario's record.* keys stays
    sc.record = best.record;
    sc.record.speed_noise = keep.speed_noise, sc.record.torque_noise = keep.torque_noise;
    sc.record.speed_quantum = keep.speed_quantum, sc.record.encoder_counts = keep.encoder_counts;
    WriteJson(args.scenario_out, ScenarioDocument(sc));
  }
  outputs.Commit();
  if (!args.quiet) {
    const Eigen::MatrixXd cov = info.inverse();
    const std::string robot = !args.config.empty()               ? "the robot of " + args.config
                              : !args.request.plant_file.empty() ? "the robot of " + args.request.plant_file
                                                                 : sc.name;
    std::cout << "excitation for " << robot << " within " << FormatNumber(limit) << " N m"
              << (speed_limit > 0.0 ? " and " + FormatNumber(speed_limit) + " rad/s" : "") << ", " << args.duration
              << " s at " << FormatNumber(args.rate) << " Hz: " << best.text << "\n  log det of the relative "
              << "information " << FormatNumber(best.logdet, 4) << " (the default multisine: "
              << FormatNumber(reference.logdet, 4) << " (the scenario's record input), " << candidates.size()
              << " candidates)\n"
              << "  relative standard error per unit torque noise and sqrt(sample):";
    for (int p = 0; p < kExciteCount; ++p)
      std::cout << " " << kExciteParams[p] << " " << FormatNumber(std::sqrt(std::max(0.0, cov(p, p))), 3);
    std::cout << "\n  wrote " << args.out
              << (args.scenario_out.empty() ? "" : ", " + args.scenario_out + " (asmc simulate --scenario " +
                                                       args.scenario_out + " --record-log LOG records with it)")
              << "\n";
  }
  return kExitOk;
}

}  // namespace asmc::app
