/// asmc: command-line front end. Subcommands: simulate, reproduce, tune, validate, scenarios.

#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/commands.h"
#include "cli/errors.h"
#include "cli/scenario_io.h"

namespace {

using namespace asmc::app;

void AddScenarioOptions(CLI::App* cmd, ScenarioRequest& req, bool with_gains = true) {
  cmd->add_option("--scenario", req.scenario,
                  "built-in scenario name (paper-infinity, paper-circle) or YAML file")
      ->capture_default_str();
  cmd->add_option("--set", req.sets,
                  "override a scenario key, e.g. --set controller.switching=sat (repeatable)");
  if (with_gains) cmd->add_option("--gains", req.gains_file, "gain-set JSON (as written by asmc tune)");
  cmd->add_option("--plant", req.plant_file,
                  "identified params.json as the true plant (and its covariance as the ensemble)");
  cmd->add_option("--nominal", req.nominal_file, "identified params.json as the controller's model");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"asmc: adaptive sliding mode control of differential-drive platforms"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("asmc ") + ASMC_VERSION);

  SimulateArgs sim;
  CLI::App* simulate = app.add_subcommand("simulate", "run one closed-loop simulation");
  AddScenarioOptions(simulate, sim.request);
  simulate->add_option("--out", sim.out_csv, "write the run log CSV here");
  simulate->add_option("--metrics", sim.metrics_json, "write the run metrics JSON here");
  simulate->add_option("--plot", sim.plot_dir, "write figures (PNG) into this folder");
  simulate->add_option(
      "--record-log", sim.record_log,
      "record a wheel log of the plant (record.* keys: excitation, rate, noise; docs/identification.md)");
  simulate->add_flag("--quiet,-q", sim.quiet, "print nothing on success");

  ReproduceArgs rep;
  CLI::App* reproduce =
      app.add_subcommand("reproduce", "the paper's experiment on both scenarios, sign and sat switching");
  reproduce->add_option("--out", rep.out_dir, "output folder")->capture_default_str();
  reproduce->add_option("--sat-width", rep.sat_width, "boundary-layer width of the sat runs [m/s]")
      ->capture_default_str();
  reproduce->add_option("--threads", rep.threads, "threads (0 = all cores)")->capture_default_str();
  reproduce->add_flag("--quiet,-q", rep.quiet, "print only the output folder");

#ifdef ASMC_WITH_TUNING
  TuneArgs tune;
  CLI::App* tune_cmd =
      app.add_subcommand("tune", "tune the ASMC gains across an ensemble of uncertain plants");
  AddScenarioOptions(tune_cmd, tune.request);
  tune_cmd->add_option("--out", tune.out, "gain set JSON to write")->capture_default_str();
  tune_cmd->add_option("--config", tune.config,
                       "tuning config YAML (bounds, objective, search; docs/tuning.md)");
  tune_cmd->add_option("--algorithm", tune.algorithm,
                       "NLopt algorithm name, RANDOM, or default (GN_CRS2_LM then LN_BOBYQA)");
  tune_cmd->add_option("--budget", tune.budget, "evaluations in all (default 600)");
  tune_cmd->add_option("--max-time", tune.max_time, "wall-time budget in seconds (0 = none)");
  tune_cmd->add_option("--ensemble", tune.ensemble, "random ensemble members (default 16)");
  tune_cmd->add_option("--seed", tune.seed, "seed of the ensemble and of NLopt (default 1)");
  tune_cmd->add_option("--objective", tune.objective,
                       "AGG[,metric=weight]..., AGG = mean | cvar:ALPHA | quantile:Q | worst");
  tune_cmd->add_option("--threads", tune.threads, "threads (0 = all cores)");
  tune_cmd->add_option("--checkpoint", tune.checkpoint, "write a checkpoint here every few seconds");
  tune_cmd->add_flag("--resume", tune.resume, "continue the job recorded in --checkpoint");
  tune_cmd->add_option("--trace", tune.trace, "convergence trace CSV (default: next to --out)");
  tune_cmd->add_flag("--quiet,-q", tune.quiet, "no progress and no summary");

  ValidateArgs val;
  CLI::App* validate = app.add_subcommand("validate", "score a gain set on fresh ensemble members");
  AddScenarioOptions(validate, val.request, false);
  validate->add_option("--gains", val.gains, "gain set to validate")->required();
  validate->add_option(
      "--baseline", val.baseline,
      "a second gain set scored on the same members ('scenario' = the scenario's own gains)");
  validate->add_option("--ensemble", val.ensemble, "members")->capture_default_str();
  validate->add_option("--seed", val.seed, "seed of the members (not the tuning seed)")->required();
  validate->add_flag("--corners", val.corners, "add the 32 box corners");
  validate->add_option("--out", val.out, "report JSON to write");
  validate->add_option("--markdown", val.markdown, "also write a markdown comparison table here");
  validate->add_option("--objective", val.objective,
                       "objective spec (default: the one the gains were tuned with)");
  validate->add_option("--tail-tolerance", val.tail_tolerance, "a member fails above this tail max error [m]")
      ->capture_default_str();
  validate->add_option("--torque-limit", val.torque_limit,
                       "a member fails above this peak torque [N m] (0 = none)");
  validate->add_option("--beta", val.beta, "confidence parameter of the failure bound")
      ->capture_default_str();
  validate->add_option("--threads", val.threads, "threads (0 = all cores)")->capture_default_str();
  validate->add_flag("--quiet,-q", val.quiet, "print nothing");
#endif

#ifdef ASMC_WITH_IDENTIFICATION
  IdentifyArgs id;
  CLI::App* identify =
      app.add_subcommand("identify", "identify friction and inertia from wheel logs (Ceres)");
  identify->add_option("logs", id.logs, "log files (CSV)")->required();
  identify->add_option("--out", id.out, "params.json to write")->capture_default_str();
  identify->add_option("--config", id.config, "identification config YAML (docs/identification.md)");
  identify
      ->add_option("--scenario", id.request.scenario, "scenario whose plant gives start values and geometry")
      ->capture_default_str();
  identify->add_option("--set", id.request.sets, "override a key of that scenario");
  identify->add_option("--columns", id.columns,
                       "column map, e.g. t=time,tau1=curR,tau2=curL,omega1=velR,omega2=velL");
  identify->add_option("--speed-unit", id.speed_unit,
                       "unit of the speed columns: rad/s or m/s (surface speed)");
  identify->add_option("--wheel-radius", id.wheel_radius, "wheel radius [m] (geometry and m/s conversion)");
  identify->add_option("--half-track", id.half_track, "half the distance between the wheels [m]");
  identify->add_option("--current-to-torque", id.current,
                       "torque columns hold motor current: KT:GEAR:ETA:BIAS");
  identify->add_flag("--unsigned-current", id.unsigned_current, "sign the torque by the direction of motion");
  identify->add_option("--resample", id.resample,
                       "resample to this period [s] (default: only when stamps are uneven)");
  identify->add_option("--method", id.method,
                       "ee, oe or both (default both: equation error, then output error)");
  identify->add_option("--parametrisation", id.parametrisation,
                       "base (entries of H) or physical (masses, inertias)");
  identify->add_option("--fix", id.fix, "NAME=VALUE[,...]: hold parameters at values");
  identify->add_option("--free", id.free, "NAME[,...]: let parameters be fitted");
  identify->add_option("--bound", id.bound, "NAME=LO:HI[,...]");
  identify->add_option("--prior", id.prior, "NAME=MEAN:SD[,...]: Gaussian priors");
  identify->add_flag("--offsets", id.offsets, "fit a constant torque offset per wheel");
  identify->add_option("--coulomb-width", id.coulomb_width,
                       "tanh smoothing of Coulomb friction in the fit [rad/s]");
  identify->add_option("--window", id.window, "differentiator window [samples, odd]");
  identify->add_option("--order", id.order, "differentiator polynomial order");
  identify->add_option("--segment", id.segment, "output-error shooting segment [s]");
  identify->add_option("--substeps", id.substeps, "RK4 steps per sample in output error");
  identify->add_option("--loss", id.loss, "robust loss: none, huber:SCALE or cauchy:SCALE");
  identify->add_option("--holdout", id.holdout,
                       "fraction at the end of each log held out for validation (default 0.25)");
  identify->add_option("--validate-on", id.validate_on,
                       "whole log files held out for validation (instead of --holdout)");
  identify->add_option("--plot", id.plot_dir, "write fit figures into this folder");
  identify->add_option("--threads", id.threads, "threads for Ceres");
  identify->add_flag("--quiet,-q", id.quiet, "print nothing");
#endif

  std::string show;
  CLI::App* scenarios = app.add_subcommand("scenarios", "list the built-in scenarios, or print one");
  scenarios->add_option("--show", show, "print this built-in scenario's YAML");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "asmc: error: " << e.what() << " (see asmc --help)\n";
    return kExitBadInput;
  }

  try {
    if (simulate->parsed()) return RunSimulate(sim);
    if (reproduce->parsed()) return RunReproduce(rep);
#ifdef ASMC_WITH_IDENTIFICATION
    if (identify->parsed()) return RunIdentify(id);
#endif
#ifdef ASMC_WITH_TUNING
    if (tune_cmd->parsed()) return RunTune(tune);
    if (validate->parsed()) return RunValidate(val);
#endif
    if (scenarios->parsed()) {
      if (!show.empty()) {
        const std::string text = BuiltinScenarioText(show);
        if (text.empty()) throw InputError("--show: no built-in scenario '" + show + "'");
        std::cout << text;
      } else {
        for (const auto& n : BuiltinScenarioNames()) std::cout << n << "\n";
      }
      return kExitOk;
    }
  } catch (const InputError& e) {
    std::cerr << "asmc: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "asmc: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "asmc: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return kExitOk;
}
