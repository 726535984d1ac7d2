/// asmc: command-line front end. Subcommands: simulate, reproduce, tune,
/// validate, stress, identify, scenarios; each declares its flags in one
/// function and runs through one dispatch.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "cli/cleanup.h"
#include "cli/cluster.h"
#include "cli/module.h"
#include "cli/commands.h"
#include "cli/config_schema.h"
#include "cli/errors.h"
#ifdef ASMC_WITH_TUNING
#include "cli/job_io.h"
#include "cli/tune_config.h"
#endif
#include "cli/scenario_docs.h"
#include "cli/scenario_io.h"
#include "core/format.h"
#include "core/laws.h"
#include "core/stop.h"

namespace {

using namespace asmc::app;

/// A whole-number flag in [lo, hi]: written in any number syntax ("1000",
/// "1e3", "1000.0"), and refused in one line that gives the range.
CLI::Validator WholeNumber(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const std::string allowed = "must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        double v = 0.0;
        if (!asmc::ParseFiniteNumber(text, &v)) return allowed + " (got '" + text + "')";
        if (std::floor(v) != v) return allowed + " (got " + text + ", not whole)";
        if (v < static_cast<double>(lo) || v > static_cast<double>(hi)) return allowed + " (got " + text + ")";
        text = std::to_string(static_cast<long long>(v));
        return {};
      },
      "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

/// The --scenario options of each subcommand, to learn after parsing
/// whether --scenario was given.
std::vector<std::pair<CLI::Option*, ScenarioRequest*>> g_scenario_options;

void AddScenarioOptions(CLI::App* cmd, ScenarioRequest& req, bool with_gains = true) {
  g_scenario_options.emplace_back(
      cmd->add_option(
             "--scenario", req.scenario,
             "built-in scenario name (paper-infinity, paper-circle) or YAML file; with a gain file that "
             "records its conditions, those are the scenario")
          ->capture_default_str(),
      &req);
  cmd->add_option(
         "--conditions", req.conditions,
         "with a gain file: recorded (its tuning conditions, the default) or scenario (--scenario as is)")
      ->capture_default_str();
  cmd->add_option("--set", req.sets,
                  "override a scenario key, e.g. --set controller.switching=sat (repeatable)");
  if (with_gains) cmd->add_option("--gains", req.gains_file, "gain-set JSON (as written by asmc tune)");
  cmd->add_option("--plant", req.plant_file,
                  "identified params.json as the true plant (and its covariance as the ensemble)");
  cmd->add_option("--inflate", req.inflate,
                  "with --plant: the ensemble's standard deviations times K (default 1)");
  cmd->add_option("--nominal", req.nominal_file, "identified params.json as the controller's model");
}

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
  AddScenarioOptions(cmd, a.request);
  cmd->add_option("--out", a.out_csv, "write the run log CSV here");
  cmd->add_option("--metrics", a.metrics_json, "write the run metrics JSON here");
  cmd->add_option("--plot", a.plot_dir, "write figures (PNG) into this folder");
  cmd->add_option(
      "--record-log", a.record_log,
      "record a wheel log of the plant (record.* keys: excitation, rate, noise; docs/identification.md)");
  cmd->add_flag("--quiet,-q", a.quiet, "print nothing on success");
  return [args] { return RunSimulate(*args); };
}

/// One option of a subcommand, declared once (the option-table design of
/// docs/files.md): its flag, help, where its value goes and, for numbers,
/// the range it must lie in; CLI11's option, its help text with the
/// default and the one-line refusal follow from the row.
struct OptionRow {
  const char* flag;
  const char* help;
  std::variant<std::string*, double*, bool*> target;
  double lo = -std::numeric_limits<double>::infinity();  ///< numbers: the range, lo < value <= hi
  double hi = std::numeric_limits<double>::infinity();
};

void AddOptionTable(CLI::App* cmd, const std::vector<OptionRow>& rows) {
  for (const OptionRow& row : rows) {
    if (auto* text = std::get_if<std::string*>(&row.target)) {
      cmd->add_option(row.flag, **text, row.help)->capture_default_str();
    } else if (auto* flag = std::get_if<bool*>(&row.target)) {
      cmd->add_flag(row.flag, **flag, row.help);
    } else {
      const double lo = row.lo, hi = row.hi;
      cmd->add_option(row.flag, *std::get<double*>(row.target), row.help)
          ->capture_default_str()
          ->check(CLI::Validator(
              [lo, hi](std::string& value) {
                double v = 0.0;
                std::ostringstream allowed;
                allowed << "must be a number in (" << lo << ", " << hi << "] (got '" << value << "')";
                if (!asmc::ParseFiniteNumber(value, &v) || !(v > lo && v <= hi))
                  return allowed.str();
                return std::string();
              },
              "NUMBER"));
    }
  }
}

Runner AddReport(CLI::App* cmd) {
  auto args = std::make_shared<ReportArgs>();
  ReportArgs& a = *args;
  AddOptionTable(cmd, {
                          {"--gains", "a gain file written by tune (its trace CSV beside it is drawn too)", &a.gains},
                          {"--validation", "a validate --out document", &a.validation},
                          {"--stress", "a stress --out document", &a.stress},
                          {"--params", "an identify --out document (params.json)", &a.params},
                          {"--out", "the HTML page to write", &a.out},
                      });
  return [args] { return RunReport(*args); };
}

Runner AddExport(CLI::App* cmd) {
  auto args = std::make_shared<ExportArgs>();
  ExportArgs& a = *args;
  AddScenarioOptions(cmd, a.request);
  AddOptionTable(cmd, {
                          {"--out", "folder for asmc_controller.h, asmc_replay.c and asmc_replay.csv", &a.out_dir},
                          {"--replay-duration", "seconds of the replay run (its rows prove the export)",
                           &a.replay_duration, 0.0, 3600.0},
                          {"--quiet,-q", "print nothing on success", &a.quiet},
                      });
  return [args] { return RunExport(*args); };
}

#ifdef ASMC_WITH_TUNING
Runner AddAdaptationMap(CLI::App* cmd) {
  auto args = std::make_shared<AdaptationMapArgs>();
  AdaptationMapArgs& a = *args;
  AddScenarioOptions(cmd, a.request, false);
  AddOptionTable(cmd, {
                          {"--gains", "gain file written by tune --controller auto (its comparison of laws)", &a.gains},
                          {"--events", "scales of the recorded load and terrain changes, comma-separated", &a.events},
                          {"--noise", "scales of the recorded sensor noise, comma-separated", &a.noise},
                          {"--ensemble", "held-out members per cell", &a.ensemble, 0.0, 100000.0},
                          {"--seed", "seed of the members (not the tuning seed)", &a.seed},
                          {"--threads", "threads (0: all cores)", &a.threads, -1.0, 4096.0},
                          {"--retune", "a tune config: tune every law again in each cell, from the gain file's seed",
                           &a.retune},
                          {"--budget", "evaluations of each law's tuning in each cell (with --retune)", &a.budget, 0.0,
                           1e7},
                          {"--out", "map JSON to write", &a.out},
                          {"--markdown", "also the map as markdown tables", &a.markdown},
                          {"--plot", "folder for adaptation-map.png", &a.plot_dir},
                          {"--quiet,-q", "print nothing on success", &a.quiet},
                      });
  return [args, cmd] {
    args->budget_given = cmd->count("--budget") > 0;
    return RunAdaptationMap(*args);
  };
}
#endif

Runner AddPlantServer(CLI::App* cmd) {
  auto args = std::make_shared<PlantServerArgs>();
  PlantServerArgs& a = *args;
  AddScenarioOptions(cmd, a.request);
  AddOptionTable(cmd, {
                          {"--port", "UDP port on 127.0.0.1 (0: any free port)", &a.port, -1.0, 65535.0},
                          {"--rate", "control rate [Hz]", &a.rate, 0.0, 20000.0},
                          {"--duration", "wall-clock seconds of the session", &a.duration, 0.0, 3600.0},
                          {"--wait", "seconds to wait for the controller's hello", &a.wait, 0.0, 3600.0},
                          {"--out", "report JSON to write", &a.out},
                          {"--markdown", "also a markdown report here", &a.markdown},
                          {"--quiet,-q", "print nothing on success", &a.quiet},
                      });
  return [args] { return RunPlantServer(*args); };
}

Runner AddHil(CLI::App* cmd) {
  auto args = std::make_shared<HilArgs>();
  HilArgs& a = *args;
  AddScenarioOptions(cmd, a.request);
  AddOptionTable(cmd, {
                          {"--rate", "control rate [Hz]", &a.rate, 0.0, 20000.0},
                          {"--duration", "wall-clock seconds of the session", &a.duration, 0.0, 3600.0},
                          {"--out", "report JSON to write", &a.out},
                          {"--markdown", "also a markdown report here", &a.markdown},
                          {"--client-source", "the controller process's C source (built with cc)", &a.client_source},
                          {"--real", "the client's arithmetic: double or float (-DASMC_REAL=float)", &a.real},
                          {"--quiet,-q", "print nothing on success", &a.quiet},
                      });
  return [args] { return RunHil(*args); };
}

Runner AddReproduce(CLI::App* cmd) {
  auto args = std::make_shared<ReproduceArgs>();
  ReproduceArgs& a = *args;
  cmd->add_option("--out", a.out_dir, "output folder")->capture_default_str();
  cmd->add_option("--sat-width", a.sat_width, "boundary-layer width of the sat runs [m/s]")
      ->capture_default_str();
  cmd->add_option("--threads", a.threads, "threads (0 = all cores)")->capture_default_str()->transform(WholeNumber(0, 1024));
  cmd->add_flag("--quiet,-q", a.quiet, "print only the output folder");
  return [args] { return RunReproduce(*args); };
}

#ifdef ASMC_WITH_TUNING
Runner AddTune(CLI::App* cmd) {
  auto args = std::make_shared<TuneArgs>();
  TuneArgs& a = *args;
  AddScenarioOptions(cmd, a.request);
  cmd->add_option("--out", a.out, "gain set JSON to write")->capture_default_str();
  cmd->add_option("--config", a.config, "tuning config YAML (bounds, objective, search; docs/tuning.md)");
  cmd->add_option("--controller", a.controller,
                  "the law to tune: " + asmc::LawNameList() +
                      ", or auto: tune each and write the one with the lowest objective, with the comparison "
                      "(default: the config's controller_type, else asmc)");
  auto* no_nested = cmd->add_flag_callback("--no-nested", [&a] { a.nested = false; },
                                           "search the law alone, at half the cost (see --nested)");
  cmd->add_flag_callback("--nested", [&a] { a.nested = true; },
                "a law that contains another (smc in every ASMC law, super-twisting in "
                "adaptive-super-twisting) is tuned after it on the same members and starts from its optimum as "
                "well, so it ends no worse (default: on, or the config's nested)")
      ->excludes(no_nested);
  cmd->add_option("--algorithm", a.algorithm,
                  "NLopt algorithm name, RANDOM, or default (GN_CRS2_LM then LN_BOBYQA)");
  const asmc::tuning::TuneOptions defaults = DefaultTuneConfig().options;
  cmd->add_option("--budget", a.budget, "evaluations in all (default " + std::to_string(defaults.search.budget) + ")")
      ->transform(WholeNumber(1, 100000000));
  cmd->add_option("--max-time", a.max_time, "wall-time budget in seconds (0 = none)");
  cmd->add_option("--ensemble", a.ensemble, "random ensemble members (default " + std::to_string(defaults.members) + ")")
      ->transform(WholeNumber(1, 1000000));
  cmd->add_option("--seed", a.seed, "seed of the ensemble and of NLopt (default 1)");
  cmd->add_option("--objective", a.objective,
                  "AGG[,metric=weight]..., AGG = mean | cvar:ALPHA | quantile:Q | worst");
  cmd->add_option("--threads", a.threads, "threads (0 = all cores)")->transform(WholeNumber(0, 1024));
  cmd->add_option("--checkpoint", a.checkpoint, "write a checkpoint here every few seconds");
  cmd->add_option("--report", a.report, "also a self-contained HTML page of the job (inline SVG figures)");
  cmd->add_option("--checkpoint-every", a.checkpoint_every,
                  "seconds between checkpoints (default " + asmc::FormatNumber(kCheckpointEverySeconds) +
                      "; 0: after every evaluation)");
  cmd->add_flag("--resume", a.resume, "continue the job recorded in --checkpoint");
  cmd->add_option("--trace", a.trace, "convergence trace CSV (default: next to --out)");
  cmd->add_option("--adversarial", a.adversarial,
                  "rounds of adversarial enlargement: tune, stress, add the worst member, tune again")
      ->transform(WholeNumber(1, 100));
  cmd->add_option("--pareto", a.pareto,
                  "A,B: a trade-off front (minimise A with B bounded), e.g. tail_rms,chattering");
  cmd->add_option("--pareto-points", a.pareto_points, "points of the front, both ends included")
      ->transform(WholeNumber(2, 50))
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", a.quiet, "no progress and no summary");
  return [args] { return RunTune(*args); };
}

Runner AddValidate(CLI::App* cmd) {
  auto args = std::make_shared<ValidateArgs>();
  ValidateArgs& a = *args;
  AddScenarioOptions(cmd, a.request, false);
  cmd->add_option("--gains", a.gains, "gain set to validate")->required();
  cmd->add_option(
      "--baseline", a.baselines,
      "a gain set scored on the same members: 'scenario' (the scenario's own gains) or a gain file, "
      "then optional ,key=value controller changes, e.g. scenario,switching=sat, or ,candidate=LAW for one law "
      "of a tune --controller auto comparison (repeatable)");
  cmd->add_option("--ensemble", a.ensemble, "members")->capture_default_str()->transform(WholeNumber(1, 10000000));
  cmd->add_option("--seed", a.seed, "seed of the members (not the tuning seed)")->required();
  cmd->add_flag("--corners", a.corners, "add the 32 box corners");
  cmd->add_option("--out", a.out, "report JSON to write");
  cmd->add_option("--markdown", a.markdown, "also write a markdown comparison table here");
  cmd->add_option("--report", a.report, "also a self-contained HTML page of the job (inline SVG figures)");
  cmd->add_option("--plot", a.plot_dir,
                  "figures of the per-member distributions (tail error, torque, chattering) into this folder");
  cmd->add_option("--objective", a.objective, "objective spec (default: the one the gains were tuned with)");
  cmd->add_option("--tail-tolerance", a.tail_tolerance,
                  "a member fails above this tail max error [m] (default: as recorded, else 0.01)");
  cmd->add_option("--torque-limit", a.torque_limit,
                  "a member fails above this peak torque [N m] (0 = none; default: as recorded)");
  cmd->add_option("--limit", a.limits,
                  "METRIC=MAX (or METRIC=none): a member fails above it, e.g. chattering=2000 (repeatable)");
  cmd->add_option("--long-horizon", a.long_horizon,
                  "also run the members this long [s] and fail them on windup there (0 = off; default: as "
                  "recorded)");
  cmd->add_option("--long-members", a.long_members, "members of the long-horizon check (0 = all)")
      ->transform(WholeNumber(0, 10000000));
  cmd->add_option("--beta", a.beta, "confidence parameter of the failure bound")->capture_default_str();
  cmd->add_option("--threads", a.threads, "threads (0 = all cores)")->capture_default_str()->transform(WholeNumber(0, 1024));
  cmd->add_flag("--quiet,-q", a.quiet, "print nothing");
  return [args] { return RunValidate(*args); };
}

Runner AddStress(CLI::App* cmd) {
  auto args = std::make_shared<StressArgs>();
  StressArgs& a = *args;
  AddScenarioOptions(cmd, a.request, false);
  cmd->add_option("--gains", a.gains, "gain set to stress")->required();
  cmd->add_option("--config", a.config, "stress config YAML (target, search, sampled; docs/tuning.md)");
  cmd->add_option("--target", a.target,
                  "what to maximise: objective (member cost) or margin (failure margin)");
  cmd->add_option("--algorithm", a.algorithm, "NLopt algorithm name, RANDOM, or default");
  cmd->add_option("--budget", a.budget, "evaluations (default 200)")->transform(WholeNumber(1, 100000000));
  cmd->add_option("--max-time", a.max_time, "wall-time budget in seconds (0 = none)");
  cmd->add_option("--seed", a.seed, "seed of the search (default 1)");
  cmd->add_option("--sampled", a.sampled, "members sampled from the box for the comparison (default 200)")
      ->transform(WholeNumber(1, 1000000));
  cmd->add_option("--sampled-seed", a.sampled_seed, "their seed (default 2001)");
  cmd->add_option("--objective", a.objective, "objective spec (default: the one the gains were tuned with)");
  cmd->add_option("--tail-tolerance", a.tail_tolerance, "failure: tail max error above this [m]");
  cmd->add_option("--torque-limit", a.torque_limit, "failure: peak torque above this [N m] (0 = none)");
  cmd->add_option("--limit", a.limits, "failure: METRIC=MAX or METRIC=none (repeatable)");
  cmd->add_option("--out", a.out, "report JSON to write (the search trace goes beside it)");
  cmd->add_option("--markdown", a.markdown, "also write a markdown summary here");
  cmd->add_option("--plot", a.plot_dir, "figures of the worst member's run into this folder");
  cmd->add_option("--checkpoint", a.checkpoint, "write a checkpoint here every few seconds");
  cmd->add_option("--report", a.report, "also a self-contained HTML page of the job (inline SVG figures)");
  cmd->add_flag("--resume", a.resume, "continue the search recorded in --checkpoint");
  cmd->add_option("--trace", a.trace, "search trace CSV (default: beside --out)");
  cmd->add_option("--threads", a.threads, "threads (0 = all cores)")->capture_default_str()->transform(WholeNumber(0, 1024));
  cmd->add_flag("--quiet,-q", a.quiet, "print nothing on success");
  return [args] { return RunStress(*args); };
}
#endif

#ifdef ASMC_WITH_IDENTIFICATION
Runner AddIdentify(CLI::App* cmd) {
  auto args = std::make_shared<IdentifyArgs>();
  IdentifyArgs& a = *args;
  cmd->add_option("logs", a.logs, "log files (CSV)")->required();
  cmd->add_option("--out", a.out, "params.json to write")->capture_default_str();
  cmd->add_option("--config", a.config, "identification config YAML (docs/identification.md)");
  cmd->add_option("--scenario", a.request.scenario, "scenario whose plant gives start values and geometry")
      ->capture_default_str();
  cmd->add_option("--set", a.request.sets, "override a key of that scenario");
  cmd->add_option("--columns", a.columns,
                  "column map, e.g. t=time,tau1=curR,tau2=curL,omega1=velR,omega2=velL");
  cmd->add_option("--speed-unit", a.speed_unit, "unit of the speed columns: rad/s or m/s (surface speed)");
  cmd->add_option("--wheel-radius", a.wheel_radius, "wheel radius [m] (geometry and m/s conversion)");
  cmd->add_option("--half-track", a.half_track, "half the distance between the wheels [m]");
  cmd->add_option("--current-to-torque", a.current, "torque columns hold motor current: KT:GEAR:ETA:BIAS");
  cmd->add_flag("--unsigned-current", a.unsigned_current, "sign the torque by the direction of motion");
  cmd->add_option("--resample", a.resample,
                  "resample to this period [s] (default: only when stamps are uneven)");
  cmd->add_option("--method", a.method, "ee, oe or both (default both: equation error, then output error)");
  cmd->add_option("--parametrisation", a.parametrisation,
                  "base (entries of H) or physical (masses, inertias)");
  cmd->add_option("--fix", a.fix, "NAME=VALUE[,...]: hold parameters at values");
  cmd->add_option("--free", a.free, "NAME[,...]: let parameters be fitted");
  cmd->add_option("--bound", a.bound, "NAME=LO:HI[,...]");
  cmd->add_option("--prior", a.prior, "NAME=MEAN:SD[,...]: Gaussian priors");
  cmd->add_flag("--offsets", a.offsets, "fit a constant torque offset per wheel");
  cmd->add_option("--coulomb-width", a.coulomb_width,
                  "tanh smoothing of Coulomb friction in the fit [rad/s]");
  cmd->add_option("--window", a.window, "differentiator window [samples, odd]")->transform(WholeNumber(3, 100001));
  cmd->add_option("--order", a.order, "differentiator polynomial order")->transform(WholeNumber(1, 10));
  cmd->add_option("--segment", a.segment, "output-error shooting segment [s] (at least 10 samples)");
  cmd->add_option("--restart-every", a.restart_every,
                  "validation: restart the simulated run from the measured speed this often [s] (default 2)");
  cmd->add_option("--horizons", a.horizons,
                  "k-step-ahead prediction horizons: seconds (0.1s,0.5s,1.5s, the default) or samples (1,3,10)");
  cmd->add_option("--substeps", a.substeps, "RK4 steps per sample in output error")->transform(WholeNumber(0, 500));
  cmd->add_option("--starts", a.starts,
                  "output error: extra space-filling starts beside the equation-error one (default 4)")
      ->transform(WholeNumber(0, 1000));
  cmd->add_option("--loss", a.loss, "robust loss: none, huber:SCALE or cauchy:SCALE");
  cmd->add_option("--holdout", a.holdout,
                  "fraction at the end of each log held out for validation (default 0.25)");
  cmd->add_option("--validate-on", a.validate_on,
                  "whole log files held out for validation, FILE[,FILE...] (instead of --holdout)")
      ->allow_extra_args(false)
      ->take_all();
  cmd->add_option("--spread", a.spread,
                  "logs (default: refit leaving out each training log, when there are two or more) or none");
  cmd->add_option("--determined-threshold", a.determined_threshold,
                  "a parameter whose 0.3x..3x scaling moves the held-out k-step fit by less than this many "
                  "points is not determined (default 1)");
  cmd->add_option("--plot", a.plot_dir, "write fit figures into this folder");
  cmd->add_option("--report", a.report, "also a self-contained HTML page of the job (inline SVG figures)");
  cmd->add_option("--threads", a.threads, "threads for Ceres")->transform(WholeNumber(1, 1024));
  cmd->add_flag("--quiet,-q", a.quiet, "print nothing");
  return [args] { return RunIdentify(*args); };
}
#endif

Runner AddScenarios(CLI::App* cmd) {
  auto show = std::make_shared<std::string>();
  auto keys = std::make_shared<bool>(false), markdown = std::make_shared<bool>(false);
  cmd->add_option("--show", *show, "print this built-in scenario's YAML");
  cmd->add_flag("--keys", *keys, "print every scenario key with its default (paper-infinity's value)");
  cmd->add_flag("--markdown", *markdown, "with --keys: the table of docs/scenario.md (keys, meanings, defaults)");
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
    {"report", "one self-contained HTML page from the documents of tune, validate, stress and identify", AddReport},
    {"scenarios", "list the built-in scenarios, or print one", AddScenarios},
};

/// Runs the parsed subcommand; each failure kind gets its own status.
int Dispatch(const std::vector<Subcommand>& commands, int argc, char** argv) {
  try {
    for (const Subcommand& c : commands)
      if (c.cmd->parsed()) return c.run();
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
  return kExitOk;
}

/// The command line of rank 0 (or of the one process).
int RunCommandLine(int argc, char** argv) {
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
    const bool named = std::any_of(argv + 1, argv + argc,
                                   [&](const char* word) { return spec.name == std::string_view(word); });
    commands.push_back({cmd, named ? spec.add(cmd) : Runner()});
  }
  // A path flag given an empty value is a mistake, not "no output".
  const CLI::Validator non_empty(
      [](std::string& value) { return value.empty() ? std::string("must not be empty (a path)") : std::string(); },
      "PATH");
  for (CLI::App* sub : app.get_subcommands({}))
    for (CLI::Option* option : sub->get_options({}))
      for (const char* flag : {"--out", "--metrics", "--plot", "--record-log", "--checkpoint", "--trace",
                               "--markdown", "--gains", "--plant", "--nominal", "--config", "--scenario",
                               "--validate-on", "--report", "--validation", "--stress", "--params"})
        if (option->check_name(flag)) option->check(non_empty);
  // An empty name is no scenario (it would list them all and exit 0).
  if (CLI::Option* show = app.get_subcommand("scenarios")->get_option_no_throw("--show"))
    show->check(CLI::Validator(
        [](std::string& value) {
          return value.empty() ? std::string("must not be empty (a built-in scenario's name)") : std::string();
        },
        "NAME"));

  // A first word that is no subcommand: name the nearest one.
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      std::cerr << "asmc: error: unknown subcommand '" << Printable(argv[1]) << "'; did you mean '"
                << NearestKey(argv[1], names) << "'? (see asmc --help)\n";
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "asmc: error: " << e.what() << " (see asmc --help)\n";
    return kExitBadInput;
  }
  for (auto& [option, request] : g_scenario_options) request->scenario_given = option->count() > 0;
  return Dispatch(commands, argc, argv);
}

}  // namespace

int main(int argc, char** argv) {
  InstallCleanupOnSignal();
  if (const int status = cluster::Start(); status != 0) return status;
  if (cluster::Rank() > 0) return cluster::Serve();
  return cluster::Finish(RunCommandLine(argc, argv));
}
