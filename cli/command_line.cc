/// asmc's command line (cli/command_line.h): every subcommand declares its
/// options as one table (cli/options.h) and runs through one dispatch.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <string_view>
#include <utility>
#include <vector>

#include "cli/command_line.h"
#include "cluster/cluster.h"
#include "cli/module.h"
#include "cli/commands.h"
#include "app/config_schema.h"
#include "app/errors.h"
#include "cli/options.h"
#ifdef ASMC_WITH_TUNING
#include "app/job_io.h"
#include "app/tune_config.h"
#endif
#include "app/scenario_docs.h"
#include "app/signals.h"
#include "app/scenario_io.h"
#include "core/format.h"
#include "core/laws.h"
#include "core/stop.h"

namespace {

using namespace asmc::app;

/// The --scenario options of each subcommand, to learn after parsing
/// whether --scenario was given.
std::vector<std::pair<CLI::Option*, ScenarioRequest*>> g_scenario_options;

/// The options of a job on a scenario (the request), then its own rows.
void AddJobTable(CLI::App* cmd, ScenarioRequest& req, bool with_gains, std::vector<OptionRow> rows,
                 const KeyTable& keys = {}) {
  std::vector<OptionRow> all = {
      {"--scenario",
       "built-in scenario name (paper-infinity, paper-circle) or YAML file; with a gain file that records its "
       "conditions, those are the scenario",
       &req.scenario, Path()},
      {"--conditions", "with a gain file: recorded (its tuning conditions, the default) or scenario (--scenario as is)",
       &req.conditions},
      {"--set", "override a scenario key, e.g. --set controller.switching=sat (repeatable)", &req.sets},
      {"--plant", "identified params.json as the true plant (and its covariance as the ensemble)", &req.plant_file,
       Path()},
      {"--inflate", "with --plant: the ensemble's standard deviations times K (default 1)", &req.inflate},
      {"--nominal", "identified params.json as the controller's model", &req.nominal_file, Path()},
  };
  if (with_gains) all.push_back({"--gains", "gain-set JSON (as written by asmc tune)", &req.gains_file, Path()});
  all.insert(all.end(), rows.begin(), rows.end());
  AddOptionTable(cmd, all, keys);
  g_scenario_options.emplace_back(cmd->get_option("--scenario"), &req);
}

constexpr const char* kQuiet = "--quiet,-q";
constexpr const char* kReportHelp = "also a self-contained HTML page of the job (inline SVG figures)";
constexpr const char* kThreadsHelp = "threads (0: all cores)";

/// What runs a subcommand once it is parsed.
using Runner = std::function<int()>;

/// A subcommand and what runs it once it is parsed.
struct Subcommand {
  CLI::App* cmd;
  Runner run;
};

/// A defect, not the input: a short report to file, and its own status.
/// A message as one printable line: control characters from the input
/// (a carriage return, a tab, a NUL) are shown as escapes.
std::string Printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (unsigned char c : text) {
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c == '\t') out += "\\t";
    else if (c < 0x20 || c == 0x7f) {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

int ReportInternalError(const char* what, int argc, char** argv) {
  std::cerr << "asmc: internal error: " << Printable(what) << "\n"
            << "  This is a defect of asmc " << ASMC_VERSION << ", not of the input. To report it, give this "
            << "message and the command line:\n ";
  for (int i = 0; i < argc; ++i) std::cerr << " " << argv[i];
  std::cerr << "\n";
  return kExitInternal;
}

Runner AddSimulate(CLI::App* cmd) {
  auto args = std::make_shared<SimulateArgs>();
  SimulateArgs& a = *args;
  AddJobTable(cmd, a.request, true,
              {{"--out", "write the run log CSV here", &a.out_csv, Path()},
               {"--metrics", "write the run metrics JSON here", &a.metrics_json, Path()},
               {"--plot", "write figures (PNG) into this folder", &a.plot_dir, Path()},
               {"--record-log",
                "record a wheel log of the plant (record.* keys: excitation, rate, noise; docs/identification.md)",
                &a.record_log, Path()},
               {kQuiet, "print nothing on success", &a.quiet}});
  return [args] { return RunSimulate(*args); };
}

Runner AddReport(CLI::App* cmd) {
  auto args = std::make_shared<ReportArgs>();
  ReportArgs& a = *args;
  AddOptionTable(cmd, {{"--gains", "a gain file written by tune (its trace CSV beside it is drawn too)", &a.gains,
                        Path()},
                       {"--validation", "a validate --out document", &a.validation, Path()},
                       {"--stress", "a stress --out document", &a.stress, Path()},
                       {"--params", "an identify --out document (params.json)", &a.params, Path()},
                       {"--out", "the HTML page to write", &a.out, Path()}});
  return [args] { return RunReport(*args); };
}

Runner AddExport(CLI::App* cmd) {
  auto args = std::make_shared<ExportArgs>();
  ExportArgs& a = *args;
  AddJobTable(cmd, a.request, true,
              {{"--out", "folder for asmc_controller.h, asmc_replay.c and asmc_replay.csv", &a.out_dir, Path()},
               {"--replay-duration", "seconds of the replay run (its rows prove the export)", &a.replay_duration,
                Number(0.0, 3600.0, true)},
               {kQuiet, "print nothing on success", &a.quiet}});
  return [args] { return RunExport(*args); };
}

#ifdef ASMC_WITH_TUNING
Runner AddAdaptationMap(CLI::App* cmd) {
  auto args = std::make_shared<AdaptationMapArgs>();
  AdaptationMapArgs& a = *args;
  AddJobTable(
      cmd, a.request, false,
      {{"--gains", "gain file written by tune --controller auto (its comparison of laws)", &a.gains, Path()},
       {"--events", "scales of the recorded load and terrain changes, comma-separated", &a.events},
       {"--noise", "scales of the recorded sensor noise, comma-separated", &a.noise},
       {"--ensemble", "held-out members per cell", &a.ensemble, Whole(1, 100000)},
       {"--seed", "seed of the members (not the tuning seed)", &a.seed, Seed()},
       {"--threads", kThreadsHelp, &a.threads, Whole(0, 4096)},
       {"--retune", "a tune config: tune every law again in each cell, from the gain file's seed", &a.retune, Path()},
       {"--budget", "evaluations of each law's tuning in each cell (with --retune)", &a.budget, Whole(1, 10000000)},
       {"--out", "map JSON to write", &a.out, Path()},
       {"--markdown", "also the map as markdown tables", &a.markdown, Path()},
       {"--plot", "folder for adaptation-map.png", &a.plot_dir, Path()},
       {kQuiet, "print nothing on success", &a.quiet}});
  return [args, cmd] {
    args->budget_given = cmd->count("--budget") > 0;
    return RunAdaptationMap(*args);
  };
}
#endif

Runner AddPlantServer(CLI::App* cmd) {
  auto args = std::make_shared<PlantServerArgs>();
  PlantServerArgs& a = *args;
  AddJobTable(cmd, a.request, true,
              {{"--port", "UDP port on 127.0.0.1 (0: any free port)", &a.port, Whole(0, 65535)},
               {"--rate", "control rate [Hz]", &a.rate, Number(10.0, 20000.0)},
               {"--duration", "wall-clock seconds of the session", &a.duration, Number(0.0, 3600.0, true)},
               {"--wait", "seconds to wait for the controller's hello", &a.wait, Number(0.0, 3600.0, true)},
               {"--out", "report JSON to write", &a.out, Path()},
               {"--markdown", "also a markdown report here", &a.markdown, Path()},
               {kQuiet, "print nothing on success", &a.quiet}});
  return [args] { return RunPlantServer(*args); };
}

Runner AddHil(CLI::App* cmd) {
  auto args = std::make_shared<HilArgs>();
  HilArgs& a = *args;
  AddJobTable(cmd, a.request, true,
              {{"--rate", "control rate [Hz]", &a.rate, Number(10.0, 20000.0)},
               {"--duration", "wall-clock seconds of the session", &a.duration, Number(0.0, 3600.0, true)},
               {"--out", "report JSON to write", &a.out, Path()},
               {"--markdown", "also a markdown report here", &a.markdown, Path()},
               {"--client-source", "the controller process's C source (built with cc)", &a.client_source, Path()},
               {"--real", "the client's arithmetic: double or float (-DASMC_REAL=float)", &a.real,
                Choice({"double", "float"})},
               {kQuiet, "print nothing on success", &a.quiet}});
  return [args] { return RunHil(*args); };
}

Runner AddExcite(CLI::App* cmd) {
  auto args = std::make_shared<ExciteArgs>();
  ExciteArgs& a = *args;
  AddJobTable(cmd, a.request, false,
              {{"--duration", "seconds of the input", &a.duration, Number(0.0, 3600.0, true)},
               {"--rate", "sample rate of the input [Hz] (the torque is held between samples)", &a.rate,
                Number(1.0, 10000.0)},
               {"--config",
                "an identification config (docs/identification.md): the robot it describes (geometry, parameter "
                "values, else identify's start values) is the plant, and its torque_limit and speed_limit the limits",
                &a.config, Path()},
               {"--torque-limit",
                "the robot's wheel-torque limit [N m] (default: --config's or --plant's, else the scenario's)",
                &a.torque_limit, Number(0.0, 1e6)},
               {"--speed-limit",
                "the robot's wheel-speed limit [rad/s] (default: --config's or --plant's, else none): an input "
                "over it is scaled down to it",
                &a.speed_limit, Number(0.0, 1e4)},
               {"--out", "the input as CSV: t,tau1,tau2", &a.out, Path()},
               {"--scenario-out", "also the scenario with the input as its record.* keys: simulate --scenario FILE records a log with it",
                &a.scenario_out, Path()},
               {kQuiet, "print nothing on success", &a.quiet}});
  return [args] { return RunExcite(*args); };
}

Runner AddReproduce(CLI::App* cmd) {
  auto args = std::make_shared<ReproduceArgs>();
  ReproduceArgs& a = *args;
  AddOptionTable(cmd, {{"--out", "output folder", &a.out_dir, Path()},
                       {"--sat-width", "boundary-layer width of the sat runs [m/s]", &a.sat_width,
                        Number(0.0, 1e3, true)},
                       {"--threads", kThreadsHelp, &a.threads, Whole(0, 1024)},
                       {kQuiet, "print only the output folder", &a.quiet}});
  return [args] { return RunReproduce(*args); };
}

#ifdef ASMC_WITH_TUNING
/// The rows of tune and stress that are the same: the search keys of their
/// configs, and the failure criteria.
std::vector<OptionRow> SearchRows() {
  return {{"--algorithm", "NLopt algorithm name, RANDOM, or default (GN_CRS2_LM then LN_BOBYQA)",
           Key{"search.algorithm"}},
          {"--budget", "evaluations in all", Key{"search.budget"}, Whole(1, 100000000)},
          {"--max-time", "wall-time budget in seconds (0 = none)", Key{"search.max_time"}},
          {"--seed", "seed of the search (and of tune's ensemble)", Key{"search.seed"}, Seed()},
          {"--threads", kThreadsHelp, Key{"threads"}, Whole(0, 1024)}};
}

Runner AddTune(CLI::App* cmd) {
  auto args = std::make_shared<TuneArgs>();
  TuneArgs& a = *args;
  std::vector<OptionRow> rows = {
      {"--out", "gain set JSON to write", &a.out, Path()},
      {"--config", "tuning config YAML (bounds, objective, search; docs/tuning.md)", &a.config, Path()},
      {"--controller", "the law to tune (" + asmc::LawNameList() + "), or auto: tune each and write the one with the lowest objective, with the "
                       "comparison (default: the config's controller_type, else asmc)",
       &a.controller},
      {"--nested",
       "a law that contains another (smc in every ASMC law, super-twisting in adaptive-super-twisting) is tuned "
       "after it on the same members and starts from its optimum as well, so it ends no worse",
       Key{"nested", "true"}},
      {"--no-nested", "search the law alone, at half the cost (see --nested)", Key{"nested", "false"}},
      {"--ensemble", "random ensemble members", Key{"ensemble.size"}, Whole(1, 1000000)},
      {"--objective", "AGG[,metric=weight]..., AGG = mean | cvar:ALPHA | quantile:Q | worst",
       Key{"objective.aggregate"}},
      {"--checkpoint", "write a checkpoint here every few seconds", &a.checkpoint, Path()},
      {"--checkpoint-every",
       "seconds between checkpoints (default " + asmc::FormatNumber(kCheckpointEverySeconds) +
           "; 0: after every evaluation)",
       &a.checkpoint_every, Number(0.0, 86400.0)},
      {"--resume", "continue the job recorded in --checkpoint", &a.resume},
      {"--report", kReportHelp, &a.report, Path()},
      {"--trace", "convergence trace CSV (default: next to --out)", &a.trace, Path()},
      {"--adversarial", "rounds of adversarial enlargement: tune, stress, add the worst member, tune again",
       &a.adversarial, Whole(1, 100)},
      {"--pareto", "A,B: a trade-off front (minimise A with B bounded), e.g. tail_rms,chattering", &a.pareto},
      {"--pareto-points", "points of the front, both ends included", &a.pareto_points, Whole(2, 50)},
      {kQuiet, "no progress and no summary", &a.quiet}};
  const std::vector<OptionRow> search = SearchRows();
  rows.insert(rows.begin() + 5, search.begin(), search.end());
  AddJobTable(cmd, a.request, true, rows, KeysOf(a.keys, TuneConfigSchema(), DefaultTuneConfig()));
  return [args] { return RunTune(*args); };
}

/// The failure-criteria rows of validate and stress.
std::vector<OptionRow> CriteriaRows(std::string& objective, std::optional<double>& tail,
                                    std::optional<double>& torque, std::vector<std::string>& limits) {
  return {{"--objective", "objective spec (default: the one the gains were tuned with)", &objective},
          {"--tail-tolerance", "a member fails above this tail max error [m] (default: as recorded, else 0.01)",
           &tail, Number(0.0, 1e3, true)},
          {"--torque-limit", "a member fails above this peak torque [N m] (0 = none; default: as recorded)",
           &torque, Number(0.0, 1e9)},
          {"--limit", "METRIC=MAX (or METRIC=none): a member fails above it, e.g. chattering=2000 (repeatable)",
           &limits}};
}

Runner AddValidate(CLI::App* cmd) {
  auto args = std::make_shared<ValidateArgs>();
  ValidateArgs& a = *args;
  std::vector<OptionRow> rows = {
      {"--gains", "gain set to validate", &a.gains, Path(), true},
      {"--baseline",
       "a gain set scored on the same members: 'scenario' (the scenario's own gains) or a gain file, then optional "
       ",key=value controller changes, e.g. scenario,switching=sat, or ,candidate=LAW for one law of a tune "
       "--controller auto comparison (repeatable)",
       &a.baselines},
      {"--ensemble", "members", &a.ensemble, Whole(1, 10000000)},
      {"--seed", "seed of the members (not the tuning seed)", &a.seed, Seed(), true},
      {"--corners", "add the 32 box corners", &a.corners},
      {"--out", "report JSON to write", &a.out, Path()},
      {"--markdown", "also write a markdown comparison table here", &a.markdown, Path()},
      {"--report", kReportHelp, &a.report, Path()},
      {"--plot", "figures of the per-member distributions (tail error, torque, chattering) into this folder",
       &a.plot_dir, Path()},
      {"--long-horizon",
       "also run the members this long [s] and fail them on windup there (0 = off; default: as recorded)",
       &a.long_horizon, Number(0.0, 1e5)},
      {"--long-members", "members of the long-horizon check (0 = all)", &a.long_members, Whole(0, 10000000)},
      {"--beta", "confidence parameter of the failure bound", &a.beta},
      {"--threads", kThreadsHelp, &a.threads, Whole(0, 1024)},
      {kQuiet, "print nothing", &a.quiet}};
  const auto criteria = CriteriaRows(a.objective, a.tail_tolerance, a.torque_limit, a.limits);
  rows.insert(rows.begin() + 9, criteria.begin(), criteria.end());
  AddJobTable(cmd, a.request, false, rows);
  return [args] { return RunValidate(*args); };
}

Runner AddStress(CLI::App* cmd) {
  auto args = std::make_shared<StressArgs>();
  StressArgs& a = *args;
  std::vector<OptionRow> rows = {
      {"--gains", "gain set to stress", &a.gains, Path(), true},
      {"--config", "stress config YAML (target, search, sampled; docs/tuning.md)", &a.config, Path()},
      {"--target", "what to maximise: objective (member cost) or margin (failure margin)", Key{"target"}},
      {"--sampled", "members sampled from the box for the comparison", Key{"sampled.size"}, Whole(1, 1000000)},
      {"--sampled-seed", "their seed", Key{"sampled.seed"}, Seed()},
      {"--out", "report JSON to write (the search trace goes beside it)", &a.out, Path()},
      {"--markdown", "also write a markdown summary here", &a.markdown, Path()},
      {"--plot", "figures of the worst member's run into this folder", &a.plot_dir, Path()},
      {"--checkpoint", "write a checkpoint here every few seconds", &a.checkpoint, Path()},
      {"--report", kReportHelp, &a.report, Path()},
      {"--resume", "continue the search recorded in --checkpoint", &a.resume},
      {"--trace", "search trace CSV (default: beside --out)", &a.trace, Path()},
      {kQuiet, "print nothing on success", &a.quiet}};
  const auto search = SearchRows();
  const auto criteria = CriteriaRows(a.objective, a.tail_tolerance, a.torque_limit, a.limits);
  rows.insert(rows.begin() + 3, search.begin(), search.end());
  rows.insert(rows.end() - 8, criteria.begin(), criteria.end());
  AddJobTable(cmd, a.request, false, rows, KeysOf(a.keys, StressConfigSchema(), asmc::tuning::StressOptions{}));
  return [args] { return RunStress(*args); };
}
#endif

#ifdef ASMC_WITH_IDENTIFICATION
Runner AddIdentify(CLI::App* cmd) {
  auto args = std::make_shared<IdentifyArgs>();
  IdentifyArgs& a = *args;
  const std::vector<OptionRow> rows = {
      {"logs", "log files (CSV)", &a.logs, Path(), true},
      {"--out", "params.json to write", &a.out, Path()},
      {"--config", "identification config YAML (docs/identification.md)", &a.config, Path()},
      {"--scenario", "scenario whose plant gives start values and geometry", &a.request.scenario, Path()},
      {"--set", "override a key of that scenario", &a.request.sets},
      {"--columns", "column map, e.g. t=time,tau1=curR,tau2=curL,omega1=velR,omega2=velL", &a.columns},
      {"--speed-unit", "unit of the speed columns: rad/s or m/s (surface speed)", Key{"speed_unit"}},
      {"--wheel-radius", "wheel radius [m] (geometry and m/s conversion; default: the scenario's)",
       Key{"wheel_radius"}},
      {"--half-track", "half the distance between the wheels [m] (default: the scenario's)", Key{"half_track"}},
      {"--current-to-torque", "torque columns hold motor current: KT:GEAR:ETA:BIAS", Key{"current_to_torque"}},
      {"--unsigned-current", "sign the torque by the direction of motion", Key{"unsigned_current", "true"}},
      {"--resample", "resample to this period [s] (0: only when stamps are uneven)", Key{"resample"}},
      {"--method",
       "equation error (ee), output error (oe), both (ee, then oe from it), or pe (ee, then the --horizon-step "
       "prediction error)",
       Key{"method"}},
      {"--horizon", "pe: the prediction horizon of the fit [samples]", Key{"prediction_horizon"}},
      {"--parametrisation", "base (entries of H) or physical (masses, inertias)", Key{"parametrisation"}},
      {"--fix", "NAME=VALUE[,...]: hold parameters at values", &a.fix},
      {"--free", "NAME[,...]: let parameters be fitted", &a.free},
      {"--bound", "NAME=LO:HI[,...]", &a.bound},
      {"--prior", "NAME=MEAN:SD[,...]: Gaussian priors", &a.prior},
      {"--offsets", "fit a constant torque offset per wheel", Key{"offsets", "true"}},
      {"--coulomb-width", "tanh smoothing of Coulomb friction in the fit [rad/s]", Key{"coulomb_width"}},
      {"--window", "differentiator window [samples, odd]", Key{"differentiator.window"}},
      {"--order", "differentiator polynomial order", Key{"differentiator.order"}},
      {"--segment", "output-error shooting segment [s] (at least 10 samples)", Key{"segment_length"}},
      {"--restart-every", "validation: restart the simulated run from the measured speed this often [s]",
       Key{"restart_every"}},
      {"--horizons", "k-step-ahead prediction horizons: seconds (0.1s,0.5s,1.5s) or samples (1,3,10)",
       Key{"horizons"}},
      {"--substeps", "RK4 steps per sample in output error (0: as the sample period needs)", Key{"substeps"}},
      {"--starts", "output error: extra space-filling starts beside the equation-error one", Key{"starts"}},
      {"--loss", "robust loss: none, huber:SCALE or cauchy:SCALE", Key{"loss"}},
      {"--holdout", "fraction at the end of each log held out for validation", Key{"holdout"}},
      {"--validate-on", "whole log files held out for validation, FILE[,FILE...] (instead of --holdout)",
       &a.validate_on, Path()},
      {"--spread", "logs (refit leaving out each training log, when there are two or more) or none",
       Key{"spread"}},
      {"--determined-threshold",
       "a parameter whose 0.3x..3x scaling moves the held-out k-step fit by less than this many points is not "
       "determined",
       Key{"determined_threshold"}},
      {"--plot", "write fit figures into this folder", &a.plot_dir, Path()},
      {"--report", kReportHelp, &a.report, Path()},
      {"--threads", "threads for Ceres", Key{"threads"}},
      {kQuiet, "print nothing", &a.quiet}};
  const nlohmann::json config = IdentifyConfigDefaults();
  AddOptionTable(cmd, rows, {&a.keys, config.value("defaults", nlohmann::json::object()),
                             config.value("keys", std::vector<std::string>{})});
  cmd->get_option("--validate-on")->allow_extra_args(false)->take_all();
  return [args] { return RunIdentify(*args); };
}
#endif


Runner AddScenarios(CLI::App* cmd) {
  auto show = std::make_shared<std::string>();
  auto keys = std::make_shared<bool>(false), markdown = std::make_shared<bool>(false);
  AddOptionTable(cmd, {{"--show", "print this built-in scenario's YAML", show.get()},
                       {"--keys", "print every scenario key with its default (paper-infinity's value)", keys.get()},
                       {"--markdown", "with --keys: the table of docs/scenario.md (keys, meanings, defaults)",
                        markdown.get()}});
  return [show, keys, markdown] {
    if (*markdown && !*keys) throw InputError("--markdown: goes with --keys");
    if (*keys) {
      if (!show->empty()) throw InputError("--keys: prints every key; --show prints one scenario (give one)");
      std::cout << (*markdown ? ScenarioKeysMarkdown() : ScenarioKeysList());
      return kExitOk;
    }
    if (show->empty()) {
      for (const auto& n : BuiltinScenarioNames()) std::cout << n << "\n";
      return kExitOk;
    }
    const std::string text = BuiltinScenarioText(*show);
    if (text.empty()) throw InputError("--show: no built-in scenario '" + *show + "'");
    std::cout << text;
    return kExitOk;
  };
}

/// The subcommands, in the order asmc --help lists them.
struct SubcommandSpec {
  const char* name;
  const char* description;
  Runner (*add)(CLI::App* cmd);  ///< declares its options, returns its runner
};
const SubcommandSpec kSubcommands[] = {
    {"simulate", "run one closed-loop simulation", AddSimulate},
    {"reproduce", "the paper's experiment on both scenarios, sign and sat switching", AddReproduce},
    {"export", "write a gain set's controller as dependency-free C99 (asmc_controller.h) with its replay proof",
     AddExport},
    {"plant-server", "run a gain file's plant in real time over UDP on loopback, for a controller process",
     AddPlantServer},
    {"hil", "run the exported controller against the real-time plant over UDP and report deadlines and tracking",
     AddHil},
#ifdef ASMC_WITH_TUNING
    {"tune", "tune a control law's gains (or choose the law: --controller auto) across an ensemble of uncertain plants",
     AddTune},
    {"validate", "score a gain set on fresh ensemble members", AddValidate},
    {"stress", "search the uncertainty box, control period and noise seed for a gain set's worst case",
     AddStress},
    {"adaptation-map", "score the laws of a tune --controller auto comparison over event size and noise level",
     AddAdaptationMap},
#endif
#ifdef ASMC_WITH_IDENTIFICATION
    {"identify", "identify friction and inertia from wheel logs (Ceres)", AddIdentify},
#endif
    {"excite", "design an open-loop torque input that makes a plant's parameters identifiable (Fisher information)",
     AddExcite},
    {"report", "one self-contained HTML page from the documents of tune, validate, stress and identify", AddReport},
    {"scenarios", "list the built-in scenarios, or print one", AddScenarios},
};

}  // namespace

namespace asmc::app {

int RunArgs(const std::vector<std::string>& args) {
  std::vector<std::string> words = {"asmc"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  const int argc = static_cast<int>(argv.size());
  g_scenario_options.clear();
  CLI::App app{"asmc: adaptive sliding mode control of differential-drive platforms"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("asmc ") + ASMC_VERSION);
  // Every subcommand is listed (asmc --help shows them all), but only a
  // subcommand whose name is on the command line gets its options:
  // declaring all of them took about 1 ms of a 6 ms start-up
  // (results/README.md, "Start-up"). A name that is only an option's value
  // declares one subcommand too many, which does no harm.
  std::vector<Subcommand> commands;
  for (const SubcommandSpec& spec : kSubcommands) {
    CLI::App* cmd = app.add_subcommand(spec.name, spec.description);
    const bool named = std::find(args.begin(), args.end(), spec.name) != args.end();
    commands.push_back({cmd, named ? spec.add(cmd) : Runner()});
  }
  // An empty name is no scenario (it would list them all and exit 0).
  if (CLI::Option* show = app.get_subcommand("scenarios")->get_option_no_throw("--show"))
    show->check(CLI::Validator(
        [](std::string& value) {
          return value.empty() ? std::string("must not be empty (a built-in scenario's name)") : std::string();
        },
        "NAME"));
  // A first word that is no subcommand: name the nearest one.
  if (!args.empty() && args[0].rfind('-', 0) != 0) {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), args[0]) == names.end())
      throw InputError("unknown subcommand '" + args[0] + "'; did you mean '" + NearestKey(args[0], names) +
                       "'? (see asmc --help)");
  }
  try {
    app.parse(argc, argv.data());
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    throw InputError(std::string(e.what()) + " (see asmc --help)");
  }
  for (auto& [option, request] : g_scenario_options) request->scenario_given = option->count() > 0;
  for (const CLI::App* sub : app.get_subcommands()) RecordGivenOptions(*sub);
  for (const Subcommand& c : commands)
    if (c.cmd->parsed()) return c.run();
  return kExitOk;
}

int RunCommandLine(int argc, char** argv) {
  try {
    return RunArgs(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const InputError& e) {
    std::cerr << "asmc: error: " << Printable(e.what()) << "\n";
    return kExitBadInput;
  } catch (const cluster::RankFailure& e) {
    std::cerr << "asmc: error: " << Printable(e.what()) << "\n";
    return cluster::kExitRankFailed;
  } catch (const InstallError& e) {
    std::cerr << "asmc: error: " << Printable(e.what()) << "\n";
    return kExitUnavailable;
  } catch (const asmc::Stopped&) {
#ifdef ASMC_WITH_TUNING
    const int sig = LastStopSignal() ? LastStopSignal() : SIGINT;
#else
    const int sig = SIGINT;
#endif
    std::cerr << "asmc: stopped by " << (sig == SIGTERM ? "SIGTERM" : "SIGINT")
              << " before its first evaluation ended; nothing is written\n";
    return 128 + sig;
  } catch (const asmc::InternalError& e) {
    return ReportInternalError(e.what(), argc, argv);
  } catch (const std::invalid_argument& e) {
    // The libraries' checks of what the user gave (scenario, options, logs).
    std::cerr << "asmc: error: " << Printable(e.what()) << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    return ReportInternalError(e.what(), argc, argv);
  }
}

}  // namespace asmc::app
