/// `asmc adaptation-map`: the front end of the adaptation-map job
/// (app/adaptation_map.h): the map, its tables, its figure and its reading.

#include <iostream>
#include <sstream>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/run_output.h"
#include "cli/commands.h"
#include "cli/plot.h"
#include "cli/terminal.h"
#include "cluster/cluster.h"
#include "core/format.h"

namespace asmc::app {

int RunAdaptationMap(const AdaptationMapArgs& args) {
  const AdaptationMapOptions& job = args.job;
  cluster::SetRecovery("adaptation-map keeps nothing; run it again");
  if (job.gains.empty()) throw InputError("--gains: a gain file written by tune --controller auto is required");
  std::vector<InputPath> inputs = ScenarioInputs(job.request);
  inputs.push_back({"--gains", job.gains});
  inputs.push_back({"--retune", job.retune});
  CheckOutputs({{"--out", args.out}, {"--markdown", args.markdown}, {"--plot", args.plot_dir, true}}, inputs);
  const AdaptationMapSummary s = AdaptationMapJob(job, TerminalHooks(args.quiet));
  const auto& families = tuning::AdaptiveFamilies();
  const std::vector<std::vector<double>> gain = s.map.Ratios();
  const auto& events = s.options.events;
  const auto& noise = s.options.noise;
  OutputTransaction outputs;
  if (!args.out.empty()) WriteJson(args.out, s.Document());
  if (!args.markdown.empty()) WriteTextAtomically(args.markdown, s.Markdown());
  if (!args.plot_dir.empty()) {
    EnsureDirectory(args.plot_dir);
    std::ostringstream data;
    data.precision(6);
    for (std::size_t f = 0; f < families.size(); ++f) {
      for (std::size_t ei = 0; ei < events.size(); ++ei)
        for (std::size_t ni = 0; ni < noise.size(); ++ni)
          data << ni << ' ' << ei << ' ' << gain[f][ei * noise.size() + ni] << '\n';
      data << "\n\n";
    }
    const TempDataFile tmp(args.plot_dir, "map", data.str());
    const std::string src = GnuplotQuote(tmp.path());
    std::string xt, yt;
    for (std::size_t k = 0; k < noise.size(); ++k)
      xt += (k ? ", " : "") + std::string("'x") + FormatNumber(noise[k], 4) + "' " + std::to_string(k);
    for (std::size_t k = 0; k < events.size(); ++k)
      yt += (k ? ", " : "") + std::string("'x") + FormatNumber(events[k], 4) + "' " + std::to_string(k);
    std::string script =
        "set multiplot layout 1,2 title " +
        GnuplotLiteral("where adaptation pays: " + s.loaded.scenario.name +
                       " (best adaptive / fixed-gain objective; below 1 pays)") +
        "\nset palette defined (0.6 '#1a9850', 1 '#ffffbf', 1.4 '#d73027')\nset cbrange [0.6:1.4]\n"
        "set xlabel 'noise level (scale of the recorded noise)'\nset ylabel 'event size (scale of load and "
        "terrain "
        "changes)'\nset xtics (" +
        xt + ")\nset ytics (" + yt + ")\nset xrange [-0.5:" + std::to_string(noise.size() - 0.5) +
        "]\nset yrange [-0.5:" + std::to_string(events.size() - 0.5) + "]\nunset key\n";
    for (std::size_t f = 0; f < families.size(); ++f) {
      script += "set title " +
                GnuplotLiteral(std::string(families[f].name) + " family against " + families[f].fixed) +
                "\nplot " + src + " index " + std::to_string(f) + " u 1:2:3 w image, " + src + " index " +
                std::to_string(f) + " u 1:2:(sprintf('%.3f', $3)) w labels font ',10'\n";
    }
    script += "unset multiplot\n";
    RenderFigures(args.plot_dir, {{"adaptation-map.png", script, "1300,560"}});
  }
  outputs.Commit();
  if (!args.quiet) {
    std::cout << "adaptation map of " << job.gains << " over " << s.map.cells.size() << " cells (" << job.ensemble
              << " members each, seed " << job.seed << ")\n  " << s.Reading() << "\n";
    if (!args.out.empty()) std::cout << "  written to " << args.out << "\n";
  }
  return kExitOk;
}

}  // namespace asmc::app
