#pragma once
/// The subcommands of `asmc`: each one the front end of a job of app/
/// (app/jobs.h): its flags are the job's option rows and the front end's
/// own (the files it writes, -q), and it runs the job, writes its outputs,
/// draws its figures and prints. Each returns the process exit code and
/// throws InputError for bad input (reported by main as one line, exit 2).

#include <optional>
#include <string>
#include <vector>

#include "app/jobs.h"
#include "cli/options.h"

namespace asmc::app {

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 70;  ///< a defect of asmc (EX_SOFTWARE), never bad input
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitDiverged = 3;  ///< the run finished but diverged

struct SimulateArgs {
  SimulateOptions job;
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
  ExportOptions job;
  std::string out_dir;  ///< folder for asmc_controller.h, asmc_replay.c, asmc_replay.csv
  bool quiet = false;
};
int RunExport(const ExportArgs& args);

struct PlantServerArgs {
  PlantServerOptions job;
  std::string out, markdown;
  bool quiet = false;
};
int RunPlantServer(const PlantServerArgs& args);

struct HilArgs {
  HilOptions job;
  std::string out = "hil.json", markdown;
  bool quiet = false;
};
int RunHil(const HilArgs& args);

struct ExciteArgs {
  ExciteOptions job;
  std::string out, scenario_out;
  bool quiet = false;
};
int RunExcite(const ExciteArgs& args);

struct ReproduceArgs {
  ReproduceOptions job;
  std::string out_dir = "output/paper";
  bool quiet = false;
};
int RunReproduce(const ReproduceArgs& args);

/// asmc report: one page from the documents the jobs wrote.
struct ReportArgs {
  std::string gains, validation, stress, params, out;
  bool quiet = false;
};
int RunReport(const ReportArgs& args);

#ifdef ASMC_WITH_TUNING
struct TuneArgs {
  TuneOptions job;
  std::string report;  ///< --report FILE.html: the job's page (cli/report.h)
  std::string out = "gains.json";
  std::string trace;  ///< default: next to --out
  bool quiet = false;
};
int RunTune(const TuneArgs& args);

struct ValidateArgs {
  ValidateOptions job;
  std::string report;  ///< --report FILE.html: the job's page (cli/report.h)
  std::string out;
  std::string markdown;  ///< optional markdown comparison table
  std::string plot_dir;  ///< figures of the per-member distributions
  bool quiet = false;
};
int RunValidate(const ValidateArgs& args);

struct AdaptationMapArgs {
  AdaptationMapOptions job;
  std::string out, markdown, plot_dir;
  bool quiet = false;
};
int RunAdaptationMap(const AdaptationMapArgs& args);

struct StressArgs {
  StressOptions job;
  std::string report;  ///< --report FILE.html: the job's page (cli/report.h)
  std::string out, markdown, plot_dir, trace;
  bool quiet = false;
};
int RunStress(const StressArgs& args);
#endif

struct IdentifyArgs {
  IdentifyOptions job;
  std::string report;  ///< --report FILE.html: the job's page (cli/report.h)
  std::string out = "params.json";
  std::string plot_dir;
  bool quiet = false;
};
/// Runs the command in the identify module (app/identify_module.h).
int RunIdentify(const IdentifyArgs& args);
/// The command itself, inside the module (cli/cmd_identify.cc).
int RunIdentifyCommand(const IdentifyArgs& args);

}  // namespace asmc::app
