#include "app/export.h"

#include <filesystem>
#include <sstream>

#include "app/errors.h"
#include "app/file_io.h"
#include "deploy/c_export.h"

namespace asmc::app {

ExportSummary ExportJob(const ExportOptions& options, const Hooks&) {
  if (options.request.gains_file.empty()) throw InputError("--gains: the gain set to export is required");
  if (Problem p = options.Validate()) throw InputError(p.Text());
  ExportSummary s;
  s.loaded = LoadScenario(options.request);
  s.gains_path = options.request.gains_file;
  s.replay_duration = options.replay_duration;
  deploy::ExportSource in;
  in.gains_path = options.request.gains_file;
  in.gains_text = ReadTextFile(options.request.gains_file, "gain file");
  in.scenario = s.loaded.source;
  const nlohmann::json doc = ParseJsonText(in.gains_text, options.request.gains_file);
  if (doc.is_object() && doc.contains("conditions") && doc["conditions"].is_object())
    for (const auto& [key, value] : doc["conditions"].items()) in.conditions.emplace_back(key, value.dump());
  if (doc.is_object() && doc.contains("findings") && doc["findings"].is_array())
    for (const auto& f : doc["findings"]) in.findings.push_back(f.is_string() ? f.get<std::string>() : f.dump());
  s.header = deploy::ControllerHeader(s.loaded.scenario, in);
  s.replay = deploy::ReplayCsv(s.loaded.scenario, options.replay_duration);
  s.replay_counts = deploy::ReplayCountsCsv(s.loaded.scenario, options.replay_duration);
  return s;
}

std::vector<std::string> ExportSummary::Write(const std::string& folder) const {
  namespace fs = std::filesystem;
  const fs::path dir(folder);
  std::vector<std::string> paths = {(dir / "asmc_controller.h").string(), (dir / "asmc_replay.c").string(),
                                    (dir / "asmc_replay.csv").string()};
  if (!replay_counts.empty()) paths.push_back((dir / "asmc_replay_counts.csv").string());
  OutputTransaction outputs;  // every output, or none
  EnsureDirectory(folder);
  WriteTextAtomically(paths[0], header);
  WriteTextAtomically(paths[1], ReplayProgram());
  WriteTextAtomically(paths[2], replay);
  if (!replay_counts.empty()) WriteTextAtomically(paths[3], replay_counts);
  outputs.Commit();
  return paths;
}

std::string ExportSummary::ReplayProgram() { return deploy::kReplayProgram; }

std::string ExportSummary::Text(const std::string& out_dir) const {
  namespace fs = std::filesystem;
  const fs::path dir(out_dir);
  const Scenario& sc = loaded.scenario;
  std::ostringstream os;
  os << "exported " << sc.controller.type << " (" << ToString(sc.controller.switching) << ") of " << gains_path
     << " to " << (dir / "asmc_controller.h").string() << "\n"
     << "  replay: " << (dir / "asmc_replay.csv").string() << " (" << replay_duration
     << " s at Ts = " << sc.simulation.control_period << " s); check it with\n"
     << "  cc -std=c99 -O2 -I" << out_dir << " " << (dir / "asmc_replay.c").string() << " -lm -o replay && ./replay "
     << (dir / "asmc_replay.csv").string() << "\n";
  const EncoderOptions& enc = sc.simulation.encoder;
  if (enc.Enabled())
    os << "  encoders: tuned with " << enc.ticks << " ticks/rev and a " << enc.bandwidth
       << " Hz speed filter; a drive that gives counts calls asmc_controller_step_counts (its replay: ./replay "
       << (dir / "asmc_replay_counts.csv").string() << ")\n";
  else
    os << "  encoders: none in the conditions it was tuned under; asmc_controller_step takes the drive's own speed "
          "estimate\n";
  return os.str();
}

}  // namespace asmc::app
