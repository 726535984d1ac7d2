#pragma once
/// One self-contained HTML page per job (`--report FILE.html` on tune,
/// validate, stress and identify; `asmc report` for several documents;
/// docs/files.md, "Reports"): the gain set and its conditions, findings,
/// the comparison of laws, the convergence, the validation table and the
/// distributions against the baselines, the worst case, and for identify
/// the parameter table with its "not determined" marks and the prediction
/// fits. Figures are inline SVG; the page loads nothing and needs no script.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace asmc::app {

/// The documents a report shows, as the commands write them; a null
/// document is left out.
struct ReportInputs {
  nlohmann::json gains;       ///< a gain file (tune)
  std::string gains_path;     ///< where it is, for the caption
  std::vector<std::vector<double>> trace;  ///< the trace CSV's rows: evaluation, job, stage, time, cost, penalised, best
  nlohmann::json validation;  ///< validate --out
  nlohmann::json stress;      ///< stress --out
  nlohmann::json params;      ///< identify --out
  /// The command and its options as given, [[flag, value], ...] (GivenOptions
  /// of cli/options.h): the page's echo of how the job was run.
  std::string command;
  nlohmann::json options;
};

/// The page.
std::string ReportHtml(const ReportInputs& inputs);

/// The first seven columns of a trace CSV (tune's g.trace.csv), or none
/// when the file does not exist; throws InputError on a malformed file.
std::vector<std::vector<double>> ReadTraceRows(const std::string& path);

/// A line chart as inline SVG: one polyline (or points) per series, each in
/// its own colour, with its legend; `log_y` a logarithmic value axis.
struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
  bool points = false;
};
std::string SvgLineChart(const std::string& title, const std::vector<ChartSeries>& series, const std::string& x_label,
                         const std::string& y_label, bool log_y);

/// Text with &, <, > and quotes escaped for HTML.
std::string HtmlEscape(const std::string& text);

}  // namespace asmc::app
