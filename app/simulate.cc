#include "app/simulate.h"

#include <sstream>

#include "app/errors.h"
#include "app/meter.h"
#include "app/run_output.h"
#include "core/format.h"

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
  // What a kept log would hold, refused before the run rather than by
  // std::bad_alloc during it.
  const bool contact_rows = sc.contact.engine != PlantEngine::kReduced || sc.simulation.pose != PoseSource::kTruth;
  if (options.run && options.log) {
    const double rows = static_cast<double>(sc.simulation.Steps()) + 1.0;
    const double bytes = rows * static_cast<double>(sizeof(LogRow) + (contact_rows ? sizeof(ContactRow) : 0));
    if (bytes > kMaxLogBytes)
      throw InputError("simulation.duration: a run of " + FormatNumber(sc.simulation.duration, 6) + " s at " +
                       FormatNumber(sc.simulation.control_period, 6) + " s keeps " + FormatNumber(rows, 3) +
                       " log rows (" + FormatNumber(bytes / 1073741824.0, 3) + " GiB), above the " +
                       FormatNumber(kMaxLogBytes / 1073741824.0, 3) +
                       " GiB a logged run may hold; shorten it, or run it without a log (no --out, no --plot: "
                       "the metrics need none)");
  }
  if (options.record) {
    const double rows = sc.record.duration * sc.record.sample_rate + 1.0;
    if (rows * static_cast<double>(sizeof(LogSample)) > kMaxLogBytes)
      throw InputError("record.duration: " + FormatNumber(sc.record.duration, 6) + " s at " +
                       FormatNumber(sc.record.sample_rate, 6) + " Hz is " + FormatNumber(rows, 3) +
                       " samples, above the " + FormatNumber(kMaxLogBytes / 1073741824.0, 3) +
                       " GiB a recorded log may hold; shorten it or lower record.sample_rate");
    s.recorded = RecordScenarioLog(sc);
  }
  if (!options.run) return s;
  Meter meter(hooks, "simulate", "steps", 0);
  const ProgressHook progress = [&meter, &hooks](long done, long total) {
    if (hooks.StopRequested()) throw Stopped();
    meter.SetTotal(total);
    meter.Set(done);
  };
  s.result = RunScenario(sc, nullptr, 0, options.log ? &s.log : nullptr, nullptr,
                         meter.Wanted() || hooks.stop ? &progress : nullptr,
                         options.log && contact_rows ? &s.contact : nullptr);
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
