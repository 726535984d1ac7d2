/// `asmc reproduce`: the paper's experiment (docs/equations.md sections 5 and 7) on
/// both built-in scenarios with the paper's gains, once with the paper's
/// sign switching and once with sat switching, so the chattering of the
/// sign law in discrete time is measured beside its smooth counterpart.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "app/errors.h"
#include "app/file_io.h"
#include "app/meter.h"
#include "cli/plot.h"
#include "app/run_output.h"
#include "core/format.h"
#include "core/parallel.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string scenario;
  Switching switching;
  std::string folder;
  Scenario sc;
  std::vector<LogRow> log;
  RunMetrics metrics;
};

bool GainsInsideBounds(const Case& c) {
  const GainBounds b = GainBounds::Of(c.sc.controller);
  for (int i = 0; i < 2; ++i)
    if (c.metrics.k_lowest[i] < b.k_min[i] || c.metrics.k_highest[i] > b.k_max[i]) return false;
  return true;
}

std::string SummaryMarkdown(const std::vector<Case>& cases, double sat_width) {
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
       << (m.converged ? FormatNumber("%.2f", m.convergence_time) : std::string("not converged")) << " | "
       << FormatNumber("%.3f", m.reaching_time) << " | " << FormatNumber("%.3f", 1e3 * m.tail_rms_error) << " | "
       << FormatNumber("%.3f", 1e3 * m.tail_max_error) << " | " << FormatNumber("%.4g", m.chattering) << " | "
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
    const bool track = m.converged && m.convergence_time <= 9.0;
    const bool slide = m.reached && m.reaching_time <= 1.0;
    md << "| " << c.scenario << " | " << ToString(c.switching) << " | " << (track ? "holds" : "does not hold")
       << " (" << (m.converged ? FormatNumber("%.2f s", m.convergence_time) : std::string("not converged")) << ") | "
       << (slide ? "holds" : "does not hold") << " (" << FormatNumber("%.3f s", m.reaching_time) << ") | "
       << (GainsInsideBounds(c) ? "holds" : "does not hold") << " |\n";
  }
  return md.str();
}

}  // namespace

int RunReproduce(const ReproduceArgs& args) {
  CheckOutputs({{"--out", args.out_dir, true}});
  std::vector<Case> cases;
  for (const char* name : {"paper-infinity", "paper-circle"}) {
    for (Switching sw : {Switching::kSign, Switching::kSat}) {
      Case c;
      c.scenario = name;
      c.switching = sw;
      c.folder = std::string(name).substr(6) + "-" + ToString(sw);
      ScenarioRequest req;
      req.scenario = name;
      req.sets = {std::string("controller.switching=") + ToString(sw)};
      if (sw != Switching::kSign) req.sets.push_back("controller.width=" + FormatNumber("%.17g", args.sat_width));
      c.sc = LoadScenario(req).scenario;
      cases.push_back(std::move(c));
    }
  }
  ParallelFor(static_cast<int>(cases.size()), args.threads, [&](int i) {
    Case& c = cases[static_cast<std::size_t>(i)];
    c.metrics = RunScenario(c.sc, nullptr, 0, &c.log).metrics;
  });

  EnsureDirectory(args.out_dir);
  OutputTransaction outputs;  // every output, or none
  nlohmann::json all = nlohmann::json::array();
  // The figures take the time: one set per run, one close-up per scenario.
  Meter meter("reproduce", "figure sets", static_cast<long long>(cases.size() + cases.size() / 2), args.quiet);
  long long drawn = 0;
  for (const Case& c : cases) {
    meter.Set(drawn++, c.folder, -1, true);
    const std::string dir = (fs::path(args.out_dir) / c.folder).string();
    PlotRun(c.log, dir, c.scenario + ", " + ToString(c.switching) + " switching", GainBounds::Of(c.sc.controller));
    nlohmann::json j;
    j["scenario"] = c.scenario;
    j["switching"] = ToString(c.switching);
    j["width"] = c.sc.controller.width;
    j["controller"] = c.sc.controller.type;
    j["metrics"] = MetricsToJson(c.metrics);
    WriteJson((fs::path(dir) / "metrics.json").string(), j);
    all.push_back(j);
  }

  // Chattering close-up: tau1 of sign against sat over 0.2 s mid-run.
  for (std::size_t k = 0; k + 1 < cases.size(); k += 2) {
    meter.Set(drawn++, cases[k].scenario + " close-up", -1, true);
    std::ostringstream data;
    data.precision(9);
    const auto& a = cases[k].log;
    const auto& b = cases[k + 1].log;
    for (std::size_t n = 0; n < a.size() && n < b.size(); ++n) {
      if (a[n][0] < 15.0 || a[n][0] > 15.2) continue;
      data << a[n][0] << ' ' << a[n][8] << ' ' << b[n][8] << ' ' << a[n][14] << ' ' << b[n][14] << '\n';
    }
    const TempDataFile file(args.out_dir, "chatter", data.str());
    const std::string src = GnuplotQuote(file.path());
    const std::string stem = cases[k].scenario.substr(6);
    RenderFigures(
        args.out_dir,
        {{stem + "-chattering.png",
          "set multiplot layout 2,1 title " +
              GnuplotLiteral(cases[k].scenario + ": sign against sat, t = 15.0-15.2 s") +
              "\nset ylabel 'tau_1 [N m]'\nplot " + src + " u 1:2 w steps lw 1 t 'sign', " + src +
              " u 1:3 w steps lw 2 t 'sat'\nset xlabel 't [s]'\nset ylabel 's_1 [m/s]'\nplot " + src +
              " u 1:4 w l lw 1 t 'sign', " + src + " u 1:5 w l lw 2 t 'sat'\nunset multiplot"}});
  }

  WriteJson((fs::path(args.out_dir) / "metrics.json").string(), all);
  WriteTextAtomically((fs::path(args.out_dir) / "summary.md").string(),
                      SummaryMarkdown(cases, args.sat_width));
  outputs.Commit();
  meter.Finish();
  if (!args.quiet) std::cout << SummaryMarkdown(cases, args.sat_width) << "\n";
  std::cout << "paper reproduction written to " << args.out_dir << "\n";
  return kExitOk;
}

}  // namespace asmc::app
