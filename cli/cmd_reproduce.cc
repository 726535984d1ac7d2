/// `asmc reproduce`: the front end of the reproduce job (app/reproduce.h):
/// each run's figures and metrics, the chattering close-ups and the summary.

#include <filesystem>
#include <iostream>
#include <sstream>

#include "app/file_io.h"
#include "app/meter.h"
#include "app/run_output.h"
#include "cli/commands.h"
#include "cli/plot.h"
#include "cli/terminal.h"

namespace asmc::app {

namespace fs = std::filesystem;

int RunReproduce(const ReproduceArgs& args) {
  CheckOutputs({{"--out", args.out_dir, true}});
  const Hooks hooks = TerminalHooks(args.quiet);
  const ReproduceSummary s = ReproduceJob(args.job, hooks);
  const auto& cases = s.cases;

  OutputTransaction outputs;  // every output, or none; the folders it makes too
  EnsureDirectory(args.out_dir);
  // The figures take the time: one set per run, one close-up per scenario.
  Meter meter(hooks, "reproduce", "figure sets", static_cast<long long>(cases.size() + cases.size() / 2));
  long long drawn = 0;
  for (const auto& c : cases) {
    meter.Set(drawn++, c.folder, -1, true);
    const std::string dir = (fs::path(args.out_dir) / c.folder).string();
    PlotRun(c.log, dir, c.scenario + ", " + ToString(c.switching) + " switching", GainBounds::Of(c.sc.controller));
    WriteJson((fs::path(dir) / "metrics.json").string(), c.Document());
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

  WriteJson((fs::path(args.out_dir) / "metrics.json").string(), s.Document());
  const std::string summary = s.Markdown();
  WriteTextAtomically((fs::path(args.out_dir) / "summary.md").string(), summary);
  outputs.Commit();
  meter.Finish();
  if (!args.quiet) std::cout << summary << "\n" << "paper reproduction written to " << args.out_dir << "\n";
  return kExitOk;
}

}  // namespace asmc::app
