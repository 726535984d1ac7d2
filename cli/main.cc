/// asmc: command-line front end. Subcommands: simulate, reproduce, scenarios.

#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/commands.h"
#include "cli/errors.h"
#include "cli/scenario_io.h"

namespace {

using namespace asmc::app;

void AddScenarioOptions(CLI::App* cmd, ScenarioRequest& req) {
  cmd->add_option("--scenario", req.scenario,
                  "built-in scenario name (paper-infinity, paper-circle) or YAML file")
      ->capture_default_str();
  cmd->add_option("--set", req.sets,
                  "override a scenario key, e.g. --set controller.switching=sat (repeatable)");
  cmd->add_option("--gains", req.gains_file, "gain-set JSON (as written by asmc tune)");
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
