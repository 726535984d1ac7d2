/// `asmc validate`: the front end of the validate job (app/validate.h):
/// its report, the markdown table, the figures of the per-member
/// distributions, the HTML page and the table it prints.

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <sstream>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/run_output.h"
#include "cli/commands.h"
#include "cli/plot.h"
#include "cli/report.h"
#include "cli/terminal.h"
#include "cluster/cluster.h"

namespace asmc::app {
namespace {

/// distributions.png: the empirical distribution over the members of the
/// metrics a robot cares most about, one curve per gain set, with the
/// failure limits drawn where they apply.
void PlotDistributions(const std::string& dir, const std::vector<ValidateSummary::Candidate>& cs,
                       const tuning::FailureCriteria& criteria) {
  EnsureDirectory(dir);
  const std::array<int, 4> metrics = {tuning::MetricIndex("tail_max"), tuning::MetricIndex("torque_rms"),
                                      tuning::MetricIndex("chattering"), tuning::MetricIndex("tail_rms")};
  // One block per candidate: the sorted values of each metric and the share of members at or below.
  std::ostringstream data;
  data.precision(10);
  for (const ValidateSummary::Candidate& c : cs) {
    const std::size_t n = c.report.runs.size();
    std::array<std::vector<double>, 4> sorted;
    for (std::size_t m = 0; m < metrics.size(); ++m) {
      for (const RunMetrics& r : c.report.runs) sorted[m].push_back(tuning::MetricValue(r, metrics[m]));
      std::sort(sorted[m].begin(), sorted[m].end());
    }
    for (std::size_t k = 0; k < n; ++k) {
      data << static_cast<double>(k + 1) / static_cast<double>(n);
      for (const auto& v : sorted) data << ' ' << (std::isfinite(v[k]) ? v[k] : 1e300);
      data << '\n';
    }
    data << "\n\n";
  }
  const TempDataFile file(dir, "distributions", data.str());
  const std::string src = GnuplotQuote(file.path());
  std::string script =
      "set multiplot layout 2,2 title 'per-member distribution over the held-out members'\n"
      "set ylabel 'share of members at or below'\nset yrange [0:1]\nset key below font ',9' maxrows 3\n";
  for (std::size_t m = 0; m < metrics.size(); ++m) {
    const auto& info = tuning::kMetrics[metrics[m]];
    std::ostringstream title;
    title.precision(4);
    title << info.name;
    if (criteria.Limited(metrics[m]))
      title << " (a member fails above " << criteria.max[metrics[m]] << " " << info.unit << ")";
    script += "set title " + GnuplotLiteral(title.str()) + "\nset xlabel " +
              GnuplotLiteral(std::string(info.name) + " [" + info.unit + "]") + "\n";
    script += std::string(m == 2 ? "set logscale x\n" : "unset logscale x\n");
    script += "plot ";
    for (std::size_t k = 0; k < cs.size(); ++k)
      script += (k ? ", " : "") + src + " index " + std::to_string(k) + " u " + std::to_string(m + 2) +
                ":1 w steps lw 2 t " + GnuplotLiteral(cs[k].label);
    script += "\n";
  }
  script += "unset multiplot";
  RenderFigures(dir, {{"distributions.png", script, "1300,900"}});
}

}  // namespace

int RunValidate(const ValidateArgs& args) {
  const ValidateOptions& job = args.job;
  cluster::SetRecovery("validate keeps nothing; run it again");
  if (job.gains.empty()) throw InputError("--gains: a gain file is required");
  std::vector<InputPath> inputs = ScenarioInputs(job.request);
  inputs.push_back({"--gains", job.gains});
  for (const std::string& b : job.baselines) inputs.push_back({"--baseline", BaselineFile(b)});
  CheckOutputs({{"--out", args.out}, {"--markdown", args.markdown}, {"--plot", args.plot_dir, true}, {"--report", args.report}},
               inputs);
  const ValidateSummary s = ValidateJob(job, TerminalHooks(args.quiet));
  const nlohmann::json j = s.Document();
  OutputTransaction outputs;  // every output, or none
  if (!args.out.empty()) WriteJson(args.out, j);
  {
    ReportInputs page;
    page.validation = j;
    WriteJobReport(args.report, "validate", page);
  }
  if (!args.markdown.empty()) WriteTextAtomically(args.markdown, s.Markdown());
  if (!args.plot_dir.empty()) PlotDistributions(args.plot_dir, s.candidates, s.criteria);
  outputs.Commit();
  if (!args.quiet) {
    std::cout << s.Text();
    if (!args.out.empty()) std::cout << "report written to " << args.out << "\n";
  }
  return kExitOk;
}

}  // namespace asmc::app
