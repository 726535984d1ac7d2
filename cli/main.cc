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
  CLI::App* tune_cmd = app.add_subcommand("tune", "tune the ASMC gains across an ensemble of uncertain plants");
  AddScenarioOptions(tune_cmd, tune.request);
  tune_cmd->add_option("--out", tune.out, "gain set JSON to write")->capture_default_str();
  tune_cmd->add_option("--config", tune.config, "tuning config YAML (bounds, objective, search; docs/tuning.md)");
  tune_cmd->add_option("--algorithm", tune.algorithm, "NLopt algorithm name, RANDOM, or default (GN_CRS2_LM then LN_BOBYQA)");
  tune_cmd->add_option("--budget", tune.budget, "evaluations in all (default 600)");
  tune_cmd->add_option("--max-time", tune.max_time, "wall-time budget in seconds (0 = none)");
  tune_cmd->add_option("--ensemble", tune.ensemble, "random ensemble members (default 16)");
  tune_cmd->add_option("--seed", tune.seed, "seed of the ensemble and of NLopt (default 1)");
  tune_cmd->add_option("--objective", tune.objective, "AGG[,metric=weight]..., AGG = mean | cvar:ALPHA | quantile:Q | worst");
  tune_cmd->add_option("--threads", tune.threads, "threads (0 = all cores)");
  tune_cmd->add_option("--checkpoint", tune.checkpoint, "write a checkpoint here every few seconds");
  tune_cmd->add_flag("--resume", tune.resume, "continue the job recorded in --checkpoint");
  tune_cmd->add_option("--trace", tune.trace, "convergence trace CSV (default: next to --out)");
  tune_cmd->add_flag("--quiet,-q", tune.quiet, "no progress and no summary");

  ValidateArgs val;
  CLI::App* validate = app.add_subcommand("validate", "score a gain set on fresh ensemble members");
  AddScenarioOptions(validate, val.request, false);
  validate->add_option("--gains", val.gains, "gain set to validate")->required();
  validate->add_option("--baseline", val.baseline, "a second gain set scored on the same members ('scenario' = the scenario's own gains)");
  validate->add_option("--ensemble", val.ensemble, "members")->capture_default_str();
  validate->add_option("--seed", val.seed, "seed of the members (not the tuning seed)")->required();
  validate->add_flag("--corners", val.corners, "add the 32 box corners");
  validate->add_option("--out", val.out, "report JSON to write");
  validate->add_option("--markdown", val.markdown, "also write a markdown comparison table here");
  validate->add_option("--objective", val.objective, "objective spec (default: the one the gains were tuned with)");
  validate->add_option("--tail-tolerance", val.tail_tolerance, "a member fails above this tail max error [m]")->capture_default_str();
  validate->add_option("--torque-limit", val.torque_limit, "a member fails above this peak torque [N m] (0 = none)");
  validate->add_option("--beta", val.beta, "confidence parameter of the failure bound")->capture_default_str();
  validate->add_option("--threads", val.threads, "threads (0 = all cores)")->capture_default_str();
  validate->add_flag("--quiet,-q", val.quiet, "print nothing");
#endif

  std::string show;
  CLI::App* scenarios = app.add_subcommand("scenarios", "list the built-in scenarios, or print one");
  scenarios->add_option("--show", show, "print this built-in scenario's YAML");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (simulate->parsed()) return RunSimulate(sim);
    if (reproduce->parsed()) return RunReproduce(rep);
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
