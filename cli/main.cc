/// asmc: command-line front end. Subcommands: simulate, reproduce, tune, validate, scenarios.

#include <CLI/CLI.hpp>
#include <iostream>
#include <utility>
#include <vector>

#include "cli/commands.h"
#include "cli/errors.h"
#include "cli/scenario_io.h"

namespace {

using namespace asmc::app;

/// The --scenario options of each subcommand, to learn after parsing
/// whether --scenario was given.
std::vector<std::pair<CLI::Option*, ScenarioRequest*>> g_scenario_options;

void AddScenarioOptions(CLI::App* cmd, ScenarioRequest& req, bool with_gains = true) {
  g_scenario_options.emplace_back(
      cmd->add_option("--scenario", req.scenario,
                      "built-in scenario name (paper-infinity, paper-circle) or YAML file; with a gain file that "
                      "records its conditions, those are the scenario")
          ->capture_default_str(),
      &req);
  cmd->add_option("--conditions", req.conditions,
                  "with a gain file: recorded (its tuning conditions, the default) or scenario (--scenario as is)")
      ->capture_default_str();
  cmd->add_option("--set", req.sets,
                  "override a scenario key, e.g. --set controller.switching=sat (repeatable)");
  if (with_gains) cmd->add_option("--gains", req.gains_file, "gain-set JSON (as written by asmc tune)");
  cmd->add_option("--plant", req.plant_file,
                  "identified params.json as the true plant (and its covariance as the ensemble)");
  cmd->add_option("--nominal", req.nominal_file, "identified params.json as the controller's model");
}

/// A defect, not the input: a short report to file, and its own status.
int ReportInternalError(const char* what, int argc, char** argv) {
  std::cerr << "asmc: internal error: " << what << "\n"
            << "  This is a defect of asmc " << ASMC_VERSION << ", not of the input. To report it, give this "
            << "message and the command line:\n ";
  for (int i = 0; i < argc; ++i) std::cerr << " " << argv[i];
  std::cerr << "\n";
  return kExitInternal;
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
  tune_cmd->add_option("--adversarial", tune.adversarial,
                       "rounds of adversarial enlargement: tune, stress, add the worst member, tune again");
  tune_cmd->add_option("--pareto", tune.pareto,
                       "A,B: a trade-off front (minimise A with B bounded), e.g. tail_rms,chattering");
  tune_cmd->add_option("--pareto-points", tune.pareto_points, "points of the front, both ends included")
      ->capture_default_str();
  tune_cmd->add_flag("--quiet,-q", tune.quiet, "no progress and no summary");

  ValidateArgs val;
  CLI::App* validate = app.add_subcommand("validate", "score a gain set on fresh ensemble members");
  AddScenarioOptions(validate, val.request, false);
  validate->add_option("--gains", val.gains, "gain set to validate")->required();
  validate->add_option("--baseline", val.baselines,
                       "a gain set scored on the same members: 'scenario' (the scenario's own gains) or a gain file, "
                       "then optional ,key=value controller changes, e.g. scenario,switching=sat (repeatable)");
  validate->add_option("--ensemble", val.ensemble, "members")->capture_default_str();
  validate->add_option("--seed", val.seed, "seed of the members (not the tuning seed)")->required();
  validate->add_flag("--corners", val.corners, "add the 32 box corners");
  validate->add_option("--out", val.out, "report JSON to write");
  validate->add_option("--markdown", val.markdown, "also write a markdown comparison table here");
  validate->add_option("--objective", val.objective,
                       "objective spec (default: the one the gains were tuned with)");
  validate->add_option("--tail-tolerance", val.tail_tolerance,
                       "a member fails above this tail max error [m] (default: as recorded, else 0.01)");
  validate->add_option("--torque-limit", val.torque_limit,
                       "a member fails above this peak torque [N m] (0 = none; default: as recorded)");
  validate->add_option("--limit", val.limits,
                       "METRIC=MAX (or METRIC=none): a member fails above it, e.g. chattering=2000 (repeatable)");
  validate->add_option("--long-horizon", val.long_horizon,
                       "also run the members this long [s] and fail them on windup there (0 = off; default: as "
                       "recorded)");
  validate->add_option("--long-members", val.long_members, "members of the long-horizon check (0 = all)");
  validate->add_option("--beta", val.beta, "confidence parameter of the failure bound")
      ->capture_default_str();
  validate->add_option("--threads", val.threads, "threads (0 = all cores)")->capture_default_str();
  validate->add_flag("--quiet,-q", val.quiet, "print nothing");

  StressArgs st;
  CLI::App* stress = app.add_subcommand(
      "stress", "search the uncertainty box, control period and noise seed for a gain set's worst case");
  AddScenarioOptions(stress, st.request, false);
  stress->add_option("--gains", st.gains, "gain set to stress")->required();
  stress->add_option("--config", st.config, "stress config YAML (target, search, sampled; docs/tuning.md)");
  stress->add_option("--target", st.target, "what to maximise: objective (member cost) or margin (failure margin)");
  stress->add_option("--algorithm", st.algorithm, "NLopt algorithm name, RANDOM, or default");
  stress->add_option("--budget", st.budget, "evaluations (default 200)");
  stress->add_option("--max-time", st.max_time, "wall-time budget in seconds (0 = none)");
  stress->add_option("--seed", st.seed, "seed of the search (default 1)");
  stress->add_option("--sampled", st.sampled, "members sampled from the box for the comparison (default 200)");
  stress->add_option("--sampled-seed", st.sampled_seed, "their seed (default 2001)");
  stress->add_option("--objective", st.objective, "objective spec (default: the one the gains were tuned with)");
  stress->add_option("--tail-tolerance", st.tail_tolerance, "failure: tail max error above this [m]");
  stress->add_option("--torque-limit", st.torque_limit, "failure: peak torque above this [N m] (0 = none)");
  stress->add_option("--limit", st.limits, "failure: METRIC=MAX or METRIC=none (repeatable)");
  stress->add_option("--out", st.out, "report JSON to write (the search trace goes beside it)");
  stress->add_option("--markdown", st.markdown, "also write a markdown summary here");
  stress->add_option("--plot", st.plot_dir, "figures of the worst member's run into this folder");
  stress->add_option("--checkpoint", st.checkpoint, "write a checkpoint here every few seconds");
  stress->add_flag("--resume", st.resume, "continue the search recorded in --checkpoint");
  stress->add_option("--trace", st.trace, "search trace CSV (default: beside --out)");
  stress->add_option("--threads", st.threads, "threads (0 = all cores)")->capture_default_str();
  stress->add_flag("--quiet,-q", st.quiet, "print nothing on success");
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

  for (auto& [option, request] : g_scenario_options) request->scenario_given = option->count() > 0;

  try {
    if (simulate->parsed()) return RunSimulate(sim);
    if (reproduce->parsed()) return RunReproduce(rep);
#ifdef ASMC_WITH_IDENTIFICATION
    if (identify->parsed()) return RunIdentify(id);
#endif
#ifdef ASMC_WITH_TUNING
    if (tune_cmd->parsed()) return RunTune(tune);
    if (validate->parsed()) return RunValidate(val);
    if (stress->parsed()) return RunStress(st);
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
  } catch (const asmc::InternalError& e) {
    return ReportInternalError(e.what(), argc, argv);
  } catch (const std::invalid_argument& e) {
    // The libraries' checks of what the user gave (scenario, options, logs).
    std::cerr << "asmc: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    return ReportInternalError(e.what(), argc, argv);
  }
  return kExitOk;
}
