#include "app/reproduce.h"

#include <sstream>

#include "app/errors.h"
#include "app/run_output.h"
#include "app/scenario_io.h"
#include "core/format.h"
#include "core/parallel.h"

namespace asmc::app {
namespace {

using Case = ReproduceSummary::Case;

bool GainsInsideBounds(const Case& c) {
  bool inside = true;
  VisitLaw(c.sc.controller.Active(), [&](const auto& law) {
    for (int i = 0; i < 2; ++i)
      if (c.metrics.k_lowest[i] < law.GainFloor(i) || c.metrics.k_highest[i] > law.GainCeiling(i)) inside = false;
  });
  return inside;
}

}  // namespace

ReproduceSummary ReproduceJob(const ReproduceOptions& options, const Hooks& hooks) {
  if (Problem p = options.Validate()) throw InputError(p.Text());
  ReproduceSummary out;
  out.sat_width = options.sat_width;
  for (const char* name : {"paper-infinity", "paper-circle"}) {
    for (Switching sw : {Switching::kSign, Switching::kSat}) {
      Case c;
      c.scenario = name;
      c.switching = sw;
      c.folder = std::string(name).substr(6) + "-" + ToString(sw);
      ScenarioRequest req;
      req.scenario = name;
      req.sets = {std::string("controller.switching=") + ToString(sw)};
      if (sw != Switching::kSign) req.sets.push_back("controller.width=" + FormatNumber("%.17g", options.sat_width));
      c.sc = LoadScenario(req).scenario;
      out.cases.push_back(std::move(c));
    }
  }
  ParallelFor(static_cast<int>(out.cases.size()), static_cast<int>(options.threads), [&](int i) {
    Case& c = out.cases[static_cast<std::size_t>(i)];
    c.metrics = RunScenario(c.sc, nullptr, 0, &c.log).metrics;
    if (hooks.StopRequested()) throw Stopped();
  });
  return out;
}

nlohmann::json Case::Document() const {
  nlohmann::json j;
  j["scenario"] = scenario;
  j["switching"] = ToString(switching);
  j["width"] = sc.controller.width;
  j["controller"] = sc.controller.type;
  j["metrics"] = MetricsToJson(metrics);
  return j;
}

nlohmann::json ReproduceSummary::Document() const {
  nlohmann::json all = nlohmann::json::array();
  for (const Case& c : cases) all.push_back(c.Document());
  return all;
}

std::string ReproduceSummary::Markdown() const {
  std::ostringstream md;
  md << "| scenario | switching | \\|e\\| < 1 cm after [s] | reaching time of s [s] | tail RMS \\|e\\| [mm] "
        "| tail max \\|e\\| [mm] | chattering [N m/s] | RMS torque [N m] | peak torque [N m] | k1 range | k2 "
        "range "
        "| k at K_max (k1/k2) |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Case& c : cases) {
    const RunMetrics& m = c.metrics;
    md << "| " << c.scenario << " | " << ToString(c.switching)
       << (c.switching == Switching::kSign ? "" : " (w = " + FormatNumber("%g", sat_width) + " m/s)") << " | "
       << (m.converged ? FormatNumber("%.2f", m.convergence) : std::string("not converged")) << " | "
       << FormatNumber("%.3f", m.reaching) << " | " << FormatNumber("%.3f", 1e3 * m.tail_rms) << " | "
       << FormatNumber("%.3f", 1e3 * m.tail_max) << " | " << FormatNumber("%.4g", m.chattering) << " | "
       << FormatNumber("%.4g", m.torque_rms) << " | " << FormatNumber("%.4g", m.torque_peak) << " | "
       << FormatNumber("%.2f", m.k_lowest[0]) << "-" << FormatNumber("%.2f", m.k_highest[0]) << " | "
       << FormatNumber("%.2f", m.k_lowest[1]) << "-" << FormatNumber("%.2f", m.k_highest[1]) << " | "
       << FormatNumber("%.0f", 100 * m.gain_at_max[0]) << " % / " << FormatNumber("%.0f", 100 * m.gain_at_max[1]) << " % |\n";
  }
  md << "\nAgainst what the paper reports (docs/equations.md section 7):\n\n";
  md << "| scenario | switching | paper: tracking within about 9 s | paper: s near zero within about 1 s "
        "| paper: gains inside their bounds |\n|---|---|---|---|---|\n";
  for (const Case& c : cases) {
    const RunMetrics& m = c.metrics;
    const bool track = m.converged && m.convergence <= 9.0;
    const bool slide = m.reached && m.reaching <= 1.0;
    md << "| " << c.scenario << " | " << ToString(c.switching) << " | " << (track ? "holds" : "does not hold")
       << " (" << (m.converged ? FormatNumber("%.2f s", m.convergence) : std::string("not converged")) << ") | "
       << (slide ? "holds" : "does not hold") << " (" << FormatNumber("%.3f s", m.reaching) << ") | "
       << (GainsInsideBounds(c) ? "holds" : "does not hold") << " |\n";
  }
  return md.str();
}

}  // namespace asmc::app
