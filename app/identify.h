#pragma once
/// The identify job: friction and inertia from wheel logs with Ceres
/// (identification/identify.h), with identifiability, honest uncertainty
/// (the spread of refits, the sensitivity of held-out predictions) and the
/// fit simulated on held-out data; its document is params.json
/// (app/params_document.h). It runs in the identify module
/// (app/identify_module.h) or wherever identification is linked (the
/// Python package); the config's keys: docs/identification.md.

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/config_schema.h"
#include "app/fields.h"
#include "app/hooks.h"
#include "app/log_io.h"
#include "app/params_io.h"
#include "app/scenario_io.h"
#include "identification/evidence.h"
#include "identification/identify.h"
#include "identification/prediction.h"

namespace asmc::app {

struct IdentifyOptions {
  std::vector<std::string> logs;  ///< log files (CSV), fitted
  /// Logs in memory, fitted after the files, each with the name its
  /// messages give (a Python DataFrame, for one).
  std::vector<std::pair<std::string, ident::LogTable>> tables;
  KeyFlags keys;  ///< the options that stand for keys of the identification config
  std::string config;
  ScenarioRequest request;  ///< start values and geometry come from its plant
  std::string columns;
  std::vector<std::string> fix, free, bound, prior, validate_on;
  /// The rows of the job's options; `keys` takes what a Key row is given.
  std::vector<OptionRow> Rows();
  Problem Validate() const;
};

/// What the user says about one parameter, on top of the defaults.
struct ParamOverride {
  bool has_value = false, has_fixed = false, has_lo = false, has_hi = false, has_prior = false;
  double value = 0, lo = 0, hi = 0, mean = 0, sd = 0;
  bool fixed = false;
};

/// The resolved configuration: the scenario's geometry, the config file,
/// then the options.
struct IdentifyConfig {
  LogReadOptions read;
  ident::IdentOptions ident;
  double holdout = 0.25;
  std::string holdout_source;  ///< who set the holdout: "--holdout", "FILE: holdout"; empty for the default
  std::vector<std::string> validate_on;
  double restart_every = 2.0;        ///< validation: restarted runs [s]
  std::string horizons = "0.1s,0.5s,1.5s";  ///< k-step prediction horizons (samples, or seconds with s)
  std::string horizons_source = "--horizons";
  ident::EvidenceOptions evidence;
  bool offsets = false;
  bool has_radius = false, has_half_track = false;
  /// The robot's limits per wheel, recorded for `tune --plant`; 0: the
  /// largest the training logs show.
  double torque_limit = 0.0, speed_limit = 0.0;
  std::array<ParamOverride, ident::kParamCount> overrides;
  /// asmc's defaults where they are not the library's: a global look for
  /// output error (the library's default is a single start).
  IdentifyConfig() { ident.extra_starts = 4; }
};

/// The logs to fit and the logs held out: whole files with --validate-on,
/// else the last `holdout` share of each log.
struct LogSplit {
  std::vector<ident::WheelLog> fit, held_out;
  std::vector<std::string> notes;
  std::string held_out_text = "none";
  long samples = 0;
  std::vector<int> horizons;  ///< k-step prediction, in samples of the first fitted log
};

/// The identified model simulated on the training log and on each held-out
/// log, free-running and restarted every `restart_every`; and its k-step
/// predictions on the held-out logs (on the training logs when none is held
/// out), per log and pooled.
struct Simulations {
  int substeps = 1;
  ident::FitReport train, train_restarted;
  std::vector<ident::FitReport> held_out, held_out_restarted;
  bool predicted_on_training = false;
  std::vector<std::vector<ident::PredictionScore>> predictions;  ///< per log, per horizon
  std::vector<ident::PredictionScore> pooled;                    ///< per horizon
};

struct IdentifySummary {
  IdentifyConfig cfg;
  LogSplit data;
  ident::IdentResult result;
  Simulations sim;
  ident::Evidence evidence;
  /// params.json (format asmc-params/1), listing `figures` drawn of the fit.
  nlohmann::json Document(const std::vector<std::string>& figures = {}) const;
};

IdentifySummary IdentifyJob(const IdentifyOptions& options, const Hooks& hooks = {});

/// The identification config's schema, and its defaults document.
const ConfigSchema<IdentifyConfig>& IdentifyConfigSchema();
/// {"defaults": the config's defaults document, "keys": its keys} as JSON.
std::string IdentifyDefaultsHere();
/// The robot an identification config describes (ConfiguredRobot,
/// app/identify_module.h), computed here.
PlatformParams ConfiguredRobotHere(const std::string& config, const PlatformParams& start, RobotLimits* limits);
/// A fit percentage as the summary prints it ("diverges" when not finite).
std::string Percent(double v);
/// The module table of this build's identification, without the command
/// line's entry: what a program that links it registers (SetIdentifyRunner).
struct IdentifyModule;
const IdentifyModule& IdentifyHere();
/// "a,b" items of a list option split at commas.
std::vector<std::string> SplitList(const std::vector<std::string>& items);

}  // namespace asmc::app
