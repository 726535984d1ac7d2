#include "app/simulate.h"

#include <sstream>

#include "app/errors.h"
#include "app/meter.h"
#include "app/run_output.h"

namespace asmc::app {

Problem SimulateOptions::Validate() const {
  SimulateOptions copy = *this;
  if (Problem p = ValidateRows(copy.Rows())) return p;
  if (!run && !record) return Problem("", "nothing to do: neither a run nor a recorded log");
  return {};
}

SimulateSummary SimulateJob(const SimulateOptions& options, const Hooks& hooks) {
  if (Problem p = options.Validate()) throw InputError(p.Text());
  SimulateSummary s;
  s.loaded = LoadScenario(options.request);
  const Scenario& sc = s.loaded.scenario;
  if (options.record) s.recorded = RecordScenarioLog(sc);
  if (!options.run) return s;
  Meter meter(hooks, "simulate", "steps", 0);
  const ProgressHook progress = [&meter, &hooks](long done, long total) {
    if (hooks.StopRequested()) throw Stopped();
    meter.SetTotal(total);
    meter.Set(done);
  };
  const bool contact = sc.contact.engine != PlantEngine::kReduced || sc.simulation.pose != PoseSource::kTruth;
  s.result = RunScenario(sc, nullptr, 0, options.log ? &s.log : nullptr, nullptr,
                         meter.Wanted() || hooks.stop ? &progress : nullptr,
                         options.log && contact ? &s.contact : nullptr);
  meter.Finish();
  s.ran = true;
  return s;
}

nlohmann::json SimulateSummary::Document() const {
  const Scenario& sc = loaded.scenario;
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["source"] = loaded.source;
  j["controller"] = sc.controller.type;
  j["switching"] = ToString(sc.controller.switching);
  if (sc.contact.engine != PlantEngine::kReduced) j["engine"] = ToString(sc.contact.engine);
  if (sc.simulation.pose != PoseSource::kTruth) j["pose"] = NameOf(kPoseSourceNames, sc.simulation.pose);
  j["metrics"] = MetricsToJson(result.metrics);
  return j;
}

std::string SimulateSummary::Text() const {
  const Scenario& sc = loaded.scenario;
  std::ostringstream os;
  os << "scenario " << sc.name << " (" << loaded.source << "), controller " << sc.controller.type
     << ", switching " << ToString(sc.controller.switching);
  if (sc.contact.engine != PlantEngine::kReduced) os << ", plant engine " << ToString(sc.contact.engine);
  if (sc.simulation.pose != PoseSource::kTruth) os << ", pose from odometry";
  os << "\n"
     << FormatMetrics(result.metrics);
  return os.str();
}

std::string SimulateSummary::RecordedText(const std::string& path) const {
  const Scenario& sc = loaded.scenario;
  std::ostringstream os;
  os << "recorded " << recorded.size() << " samples (" << ToString(sc.record.excitation) << ", "
     << sc.record.sample_rate << " Hz, " << sc.record.duration << " s) of " << sc.name << "'s plant to " << path
     << "\n";
  return os.str();
}

}  // namespace asmc::app
