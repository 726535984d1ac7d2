#pragma once
/// The subcommands of `asmc`. Each returns the process exit code and throws
/// InputError for bad input (reported by main as one line, exit 2).

#include <optional>
#include <string>
#include <vector>

#include "cli/options.h"
#include "app/scenario_io.h"
#include "core/reference_demand.h"

namespace asmc::app {

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 70;  ///< a defect of asmc (EX_SOFTWARE), never bad input
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitDiverged = 3;  ///< the run finished but diverged

struct SimulateArgs {
  ScenarioRequest request;
  std::string out_csv;
  std::string metrics_json;
  std::string plot_dir;
  std::string record_log;  ///< record a wheel log with the scenario's record.* options
  bool quiet = false;
};
int RunSimulate(const SimulateArgs& args);

/// asmc export: the controller of a gain set as dependency-free C
/// (docs/deploy.md).
struct ExportArgs {
  ScenarioRequest request;  ///< --gains and the scenario options, as for simulate --gains
  std::string out_dir;      ///< folder for asmc_controller.h, asmc_replay.c, asmc_replay.csv
  double replay_duration = 30.0;
  bool quiet = false;
};
int RunExport(const ExportArgs& args);

/// asmc plant-server: the plant of a gain file's conditions in real time,
/// over UDP on loopback, for a controller of the user's own.
struct PlantServerArgs {
  ScenarioRequest request;
  double port = 47000;  ///< UDP port on 127.0.0.1 (0: any free port)
  double rate = 1000.0, duration = 10.0, wait = 30.0;
  std::string out, markdown;
  bool quiet = false;
};
int RunPlantServer(const PlantServerArgs& args);

/// asmc hil: the exported controller (examples/hil/) against the plant
/// server, and the report.
struct HilArgs {
  ScenarioRequest request;
  double rate = 1000.0, duration = 10.0;
  std::string out = "hil.json", markdown;
  std::string client_source = ASMC_HIL_CLIENT_SOURCE;
  std::string real = "double";  ///< the client's ASMC_REAL: double or float
  bool quiet = false;
};
int RunHil(const HilArgs& args);

/// asmc excite: an open-loop torque input that makes the plant's
/// parameters identifiable (docs/identification.md, "Input design").
struct ExciteArgs {
  ScenarioRequest request;  ///< the plant (a scenario, or --plant params.json) and record.* sensor keys
  std::string config;       ///< an identification config: the robot it describes is the plant
  double duration = 60.0, rate = 100.0;
  double torque_limit = 0.0;  ///< [N m]; 0: the scenario's simulation.torque_limit
  double speed_limit = 0.0;   ///< [rad/s]; 0: none
  std::string out, scenario_out;
  bool quiet = false;
};
int RunExcite(const ExciteArgs& args);

struct ReproduceArgs {
  std::string out_dir = "output/paper";
  double sat_width = 0.05;
  long long threads = 0;
  bool quiet = false;
};
int RunReproduce(const ReproduceArgs& args);

}  // namespace asmc::app

namespace asmc::app {

/// asmc report: one page from the documents the jobs wrote.
struct ReportArgs {
  std::string gains, validation, stress, params, out;
};
int RunReport(const ReportArgs& args);

struct TuneArgs {
  std::string report;  ///< --report FILE.html: the job's page (cli/report.h)
  ScenarioRequest request;
  KeyFlags keys;  ///< the flags that stand for keys of the tuning config (--budget: search.budget, ...)
  std::string out = "gains.json";
  std::string config;
  std::string controller;  ///< the law to tune (default: the config's controller_type)
  std::string checkpoint;
  std::optional<double> checkpoint_every;  ///< seconds between checkpoints (default 5; 0: every evaluation)
  bool resume = false;
  bool quiet = false;
  std::string trace;  ///< default: next to --out
  std::optional<long long> adversarial;  ///< rounds of adversarial enlargement
  std::string pareto;    ///< "A,B": a trade-off front instead of one tuning job
  long long pareto_points = 7;
};
int RunTune(const TuneArgs& args);

struct ValidateArgs {
  std::string report;  ///< --report FILE.html: the job's page (cli/report.h)
  ScenarioRequest request;
  std::string gains;
  std::vector<std::string> baselines;  ///< "scenario[,key=value...]" or "FILE[,key=value...]"
  long long ensemble = 200;
  std::string seed;  ///< required
  bool corners = false;
  std::string out;
  std::string markdown;  ///< optional markdown comparison table
  std::string objective;
  std::optional<double> tail_tolerance;  ///< default: as recorded (else 0.01 m)
  std::optional<double> torque_limit;    ///< default: as recorded; 0 = none
  std::vector<std::string> limits;       ///< METRIC=MAX|none
  std::optional<double> long_horizon;    ///< default: as recorded; 0 = no long-horizon check
  std::optional<long long> long_members;
  double beta = 1e-3;
  long long threads = 0;
  std::string plot_dir;  ///< figures of the per-member distributions
  bool quiet = false;
};
int RunValidate(const ValidateArgs& args);

/// asmc adaptation-map: the laws of a `tune --controller auto` comparison
/// over a grid of event size and noise level (docs/tuning.md).
struct AdaptationMapArgs {
  ScenarioRequest request;
  std::string gains;                      ///< a gain file with a comparison of laws
  std::string events = "0,0.5,1,1.5,2";   ///< scales of the recorded events' sizes
  std::string noise = "0,0.5,1,2,3";      ///< scales of the recorded noise
  double ensemble = 100;                  ///< held-out members per cell
  std::string seed;                       ///< required: not the tuning seed
  double threads = 0;
  std::string retune;   ///< a tune config: tune every law again in each cell
  double budget = 300;  ///< evaluations of each of those tunings
  bool budget_given = false;
  std::string out, markdown, plot_dir;
  bool quiet = false;
};
int RunAdaptationMap(const AdaptationMapArgs& args);

struct StressArgs {
  std::string report;  ///< --report FILE.html: the job's page (cli/report.h)
  ScenarioRequest request;
  KeyFlags keys;  ///< the flags that stand for keys of the stress config
  std::string gains;
  std::string config;
  std::string objective;
  std::optional<double> tail_tolerance, torque_limit;
  std::vector<std::string> limits;
  std::string out, markdown, plot_dir, checkpoint, trace;
  bool resume = false;
  bool quiet = false;
};
int RunStress(const StressArgs& args);

}  // namespace asmc::app

namespace asmc::app {

struct IdentifyArgs {
  std::string report;  ///< --report FILE.html: the job's page (cli/report.h)
  std::vector<std::string> logs;
  KeyFlags keys;  ///< the flags that stand for keys of the identification config
  std::string out = "params.json";
  std::string config;
  ScenarioRequest request;  ///< start values and geometry come from its plant
  std::string columns;
  bool quiet = false;
  std::vector<std::string> fix, free, bound, prior, validate_on;
  std::string plot_dir;
};
int RunIdentify(const IdentifyArgs& args);
/// The robot an identification config describes (its geometry, Coulomb
/// width and parameter values, else identify's start values on `start`),
/// and its torque and speed limits (0 where it gives none). Loads the
/// identify module, which owns the config's schema.
PlatformParams ConfiguredRobot(const std::string& config, const PlatformParams& start, RobotLimits* limits);
/// The identification config's defaults document and keys, {"defaults",
/// "keys"} (for identify's option table); empty when the module does not load.
nlohmann::json IdentifyConfigDefaults();

}  // namespace asmc::app
