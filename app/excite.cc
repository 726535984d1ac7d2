#include "app/excite.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "app/errors.h"
#include "app/identify_module.h"
#include "app/params_io.h"
#include "core/format.h"

namespace asmc::app {

std::vector<OptionRow> ExciteOptions::Rows() {
  std::vector<OptionRow> rows = ScenarioRows(request, false);
  std::vector<OptionRow> own = {
      {"--duration", "seconds of the input", &duration, Number(0.0, 3600.0, true)},
      {"--rate", "sample rate of the input [Hz] (the torque is held between samples)", &rate, Number(1.0, 10000.0)},
      {"--config",
       "an identification config (docs/identification.md): the robot it describes (geometry, parameter "
       "values, else identify's start values) is the plant, and its torque_limit and speed_limit the limits",
       &config, Path()},
      {"--torque-limit", "the robot's wheel-torque limit [N m] (default: --config's or --plant's, else the scenario's)",
       &torque_limit, Number(0.0, 1e6)},
      {"--speed-limit",
       "the robot's wheel-speed limit [rad/s] (default: --config's or --plant's, else none): an input "
       "over it is scaled down to it",
       &speed_limit, Number(0.0, 1e4)}};
  rows.insert(rows.end(), own.begin(), own.end());
  return rows;
}

Problem ExciteOptions::Validate() const {
  ExciteOptions copy = *this;
  if (Problem p = ValidateRows(copy.Rows())) return p;
  if (!config.empty() && !request.plant_file.empty())
    return Problem("--config", "cannot be used with --plant; the robot is the config's or the file's");
  return {};
}

ExciteSummary ExciteJob(const ExciteOptions& options, const Hooks&) {
  if (Problem p = options.Validate()) throw InputError(p.Text());
  const LoadedScenario loaded = LoadScenario(options.request);
  Scenario sc = loaded.scenario;
  // The robot's limits: the flags, else an identified robot's (its torque
  // limit is the scenario's already: LoadScenario), else the config's.
  RobotLimits robot;
  if (!options.request.plant_file.empty()) {
    PlatformParams unused;
    ApplyParamsFile(options.request.plant_file, unused, nullptr, &robot);
  }
  if (!options.config.empty()) {
    sc.plant = ConfiguredRobot(options.config, sc.plant, &robot);
    // The scenario's limit is not this robot's.
    sc.simulation.torque_limit = robot.torque > 0.0 ? robot.torque : std::numeric_limits<double>::infinity();
  }
  const double limit = options.torque_limit > 0.0 ? options.torque_limit : sc.simulation.torque_limit;
  if (!std::isfinite(limit))
    throw InputError(options.config.empty() ? "--torque-limit: the scenario sets no torque limit "
                                              "(simulation.torque_limit); give the robot's limit [N m]"
                                            : "--torque-limit: " + options.config +
                                                  " gives no torque_limit; give the robot's limit [N m] here or there");
  ident::InputDesignOptions d;
  d.base = sc.record;
  d.initial = sc.initial;
  d.duration = options.duration;
  d.rate = options.rate;
  d.torque_limit = limit;
  d.speed_limit = options.speed_limit > 0.0 ? options.speed_limit : robot.speed;
  ExciteSummary s;
  s.design = ident::DesignInput(MakeWheelModel(sc.plant), d);
  s.torque_limit = limit, s.speed_limit = d.speed_limit, s.duration = options.duration, s.rate = options.rate;
  s.robot = !options.config.empty()               ? "the robot of " + options.config
            : !options.request.plant_file.empty() ? "the robot of " + options.request.plant_file
                                                  : sc.name;
  RecordOptions keep = sc.record;  // the sensor model of the scenario's record.* keys stays
  sc.record = s.design.record;
  sc.record.speed_noise = keep.speed_noise, sc.record.torque_noise = keep.torque_noise;
  sc.record.speed_quantum = keep.speed_quantum, sc.record.encoder_counts = keep.encoder_counts;
  s.scenario = sc;
  return s;
}

std::string ExciteSummary::Csv() const {
  std::ostringstream csv;
  csv.precision(9);
  csv << "t,tau1,tau2\n";
  for (const LogSample& s : design.log) csv << s.t << "," << s.tau[0] << "," << s.tau[1] << "\n";
  return csv.str();
}

nlohmann::json ExciteSummary::ScenarioDocument() const { return app::ScenarioDocument(scenario); }

std::string ExciteSummary::Text() const {
  std::ostringstream os;
  const Eigen::MatrixXd cov = design.information.inverse();
  os << "excitation for " << robot << " within " << FormatNumber(torque_limit) << " N m"
     << (speed_limit > 0.0 ? " and " + FormatNumber(speed_limit) + " rad/s" : "") << ", " << duration << " s at "
     << FormatNumber(rate) << " Hz: " << design.text << "\n  log det of the relative "
     << "information " << FormatNumber(design.logdet, 4) << " (the default multisine: "
     << FormatNumber(design.reference_logdet, 4) << " (the scenario's record input), " << design.candidates
     << " candidates)\n"
     << "  relative standard error per unit torque noise and sqrt(sample):";
  for (int p = 0; p < ident::kDesignCount; ++p)
    os << " " << ident::kDesignParams[p] << " " << FormatNumber(std::sqrt(std::max(0.0, cov(p, p))), 3);
  os << "\n";
  return os.str();
}

}  // namespace asmc::app
