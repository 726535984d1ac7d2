// asmc export: the controller of a gain set as dependency-free C99
// (docs/deploy.md), written by deploy/c_export.h with the replay that
// proves it equal to the simulator's.

#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "app/errors.h"
#include "app/file_io.h"
#include "app/scenario_io.h"
#include "deploy/c_export.h"

namespace asmc::app {
namespace {
namespace fs = std::filesystem;
}  // namespace

int RunExport(const ExportArgs& args) {
  if (args.request.gains_file.empty()) throw InputError("--gains: the gain set to export is required");
  if (args.out_dir.empty()) throw InputError("--out: a folder for asmc_controller.h is required");
  const fs::path dir(args.out_dir);
  CheckOutputs({{"--out", args.out_dir, true, {".h", ".c", ".csv"}}}, ScenarioInputs(args.request));
  const LoadedScenario loaded = LoadScenario(args.request);
  const Scenario& sc = loaded.scenario;
  deploy::ExportSource in;
  in.gains_path = args.request.gains_file;
  in.gains_text = ReadTextFile(args.request.gains_file, "gain file");
  in.scenario = loaded.source;
  const nlohmann::json doc = ParseJsonText(in.gains_text, args.request.gains_file);
  if (doc.is_object() && doc.contains("conditions") && doc["conditions"].is_object())
    for (const auto& [key, value] : doc["conditions"].items()) in.conditions.emplace_back(key, value.dump());
  if (doc.is_object() && doc.contains("findings") && doc["findings"].is_array())
    for (const auto& f : doc["findings"])
      in.findings.push_back(f.is_string() ? f.get<std::string>() : f.dump());
  const std::string header = deploy::ControllerHeader(sc, in);
  const std::string replay = deploy::ReplayCsv(sc, args.replay_duration);
  OutputTransaction outputs;  // every output, or none
  EnsureDirectory(args.out_dir);
  WriteTextAtomically((dir / "asmc_controller.h").string(), header);
  WriteTextAtomically((dir / "asmc_replay.c").string(), deploy::kReplayProgram);
  WriteTextAtomically((dir / "asmc_replay.csv").string(), replay);
  outputs.Commit();
  if (!args.quiet)
    std::cout << "exported " << sc.controller.type << " (" << ToString(sc.controller.switching) << ") of "
              << args.request.gains_file << " to " << (dir / "asmc_controller.h").string() << "\n"
              << "  replay: " << (dir / "asmc_replay.csv").string() << " (" << args.replay_duration
              << " s at Ts = " << sc.simulation.control_period << " s); check it with\n"
              << "  cc -std=c99 -O2 -I" << args.out_dir << " " << (dir / "asmc_replay.c").string()
              << " -lm -o replay && ./replay " << (dir / "asmc_replay.csv").string() << "\n";
  return kExitOk;
}

}  // namespace asmc::app
