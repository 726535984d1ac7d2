#pragma once
/// Figures drawn with gnuplot (pngcairo or svg terminal).

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "app/cleanup.h"
#include "core/contact.h"
#include "core/controller.h"
#include "core/plant_engine.h"
#include "core/simulator.h"
#ifdef ASMC_WITH_TUNING
#include "tuning/search.h"
#endif

namespace asmc::app {

/// One figure: the output file name (".png" or ".svg") and the gnuplot
/// commands that draw it (after the terminal and output are set).
struct Figure {
  std::string file;
  std::string commands;
  std::string size = "1000,650";  ///< pixels (png) or points (svg), "W,H"
};

/// Renders figures into `dir` with one gnuplot process. Each file appears
/// atomically. Throws InputError when gnuplot is missing or fails.
void RenderFigures(const std::string& dir, const std::vector<Figure>& figures);

/// Writes data rows (whitespace separated) to a temporary file in `dir`
/// that lives as long as the returned guard.
class TempDataFile {
 public:
  TempDataFile(const std::string& dir, const std::string& stem, const std::string& text);
  ~TempDataFile();
  TempDataFile(const TempDataFile&) = delete;
  TempDataFile& operator=(const TempDataFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<TemporaryPath> registered_;
};

/// Gain bounds to draw on the gain figure (none for a law whose gain does
/// not adapt).
struct GainBounds {
  bool show = false;
  double k_min[2] = {0, 0}, k_max[2] = {0, 0};
  static GainBounds Of(const ControllerConfig& controller);
};

/// Rows of a figure's data: all of a log up to kPlotRowsWhole rows (a
/// 30 s run at 1 kHz, drawn as it is), else its envelope in kPlotBuckets
/// buckets: each bucket's first and last row and, for every one of the
/// `columns` values, the rows of its minimum and maximum, in time order. A
/// figure of a 300 s run draws in seconds rather than minutes, and a
/// chattering torque still shows its whole band.
inline constexpr std::size_t kPlotRowsWhole = 40000;
inline constexpr std::size_t kPlotBuckets = 1000;
std::vector<std::size_t> PlotRows(std::size_t n, std::size_t columns,
                                  const std::function<double(std::size_t, std::size_t)>& value);

/// The run figures: trajectory.png (Pc and P0 against the reference),
/// errors.png (e1, e2), gains.png (k1, k2), sliding.png (s1, s2), torques.png.
void PlotRun(const std::vector<LogRow>& log, const std::string& dir, const std::string& title,
             const GainBounds& bounds);

/// path.png: the reference, the tracked point as the controller sees it and
/// as it truly is, over the terrain's friction patches, bumps and slope
/// (a run on the MuJoCo engine or with the pose from odometry).
void PlotPath(const std::vector<LogRow>& log, const std::vector<ContactRow>& contact, const TerrainOptions& terrain,
              const std::string& dir, const std::string& title);

/// gnuplot-safe quoting of a path, or of a label in gnuplot's enhanced
/// text syntax (x_1 is a subscript).
std::string GnuplotQuote(const std::string& text);
/// The k-th of 20 colours that stay apart from each other ("#1f77b4", ...),
/// for figures with one curve per variable; from the 21st on they repeat.
const char* DistinctColour(std::size_t k);
/// Quoted literal text: enhanced-text markup characters (_ ^ { } @ &) shown
/// as themselves, for titles made from file and scenario names.
std::string GnuplotLiteral(const std::string& text);

#ifdef ASMC_WITH_TUNING
/// One row per evaluation (job, stage, time, cost, penalised cost, best so
/// far, decision vector) and a plot of the cost and of every decision
/// variable, normalised to its range, over the evaluations.
void WriteTrace(const std::string& csv_path, const std::string& png_path, const std::vector<std::string>& names,
                const std::vector<double>& lower, const std::vector<double>& upper,
                const std::vector<std::vector<tuning::EvalRecord>>& jobs, const std::string& job_label,
                bool maximise = false);

/// The figure of a trace: "g.trace.csv" -> "g.trace.png".
std::string TraceFigure(const std::string& trace);
#endif

}  // namespace asmc::app
