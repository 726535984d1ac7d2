/// `asmc tune`: the front end of the tune job (app/tune.h): the gain file,
/// the trace and its figure, the front, the report, progress and the summary.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/gains_io.h"
#include "app/run_output.h"
#include "app/signals.h"
#include "cli/commands.h"
#include "cli/plot.h"
#include "cli/report.h"
#include "cli/terminal.h"
#include "cluster/cluster.h"
#include "core/format.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

void WriteFront(const std::string& out, const tuning::ParetoResult& front, const tuning::ParetoOptions& p) {
  const auto& a = tuning::kMetrics[p.a];
  const auto& b = tuning::kMetrics[p.b];
  std::ostringstream csv;
  csv.precision(10);
  // The gain columns are the tuned law's own.
  const std::vector<tuning::VariableReport> columns =
      front.points.empty() ? std::vector<tuning::VariableReport>{} : front.points.front().tune.variables;
  csv << "point," << a.name << "," << b.name << ",bound_" << b.name << ",dominated,knee,breaks_bound,search,repeats";
  for (const auto& v : columns) csv << "," << v.name;
  csv << "\n";
  std::ostringstream data, broken;
  data.precision(10);
  broken.precision(10);
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t i = 0; i < front.points.size(); ++i) {
    const auto& pt = front.points[i];
    const ControllerConfig& c = pt.tune.best;
    csv << i << "," << pt.a << "," << pt.b << ","
        << (std::isfinite(pt.level) ? std::to_string(pt.level) : "none") << "," << pt.dominated << ","
        << (static_cast<int>(i) == front.knee) << "," << !pt.broken.empty() << "," << pt.search << ","
        << (pt.repeats >= 0 ? std::to_string(pt.repeats) : "none");
    for (const auto& v : pt.tune.variables) csv << "," << v.value;
    csv << "\n";
    if (!pt.dominated) data << pt.b << " " << pt.a << " " << i << "\n";
    if (!pt.broken.empty()) broken << pt.b << " " << pt.a << " " << i << "\n";
    const nlohmann::json g = GainsToJson(c);
    points.push_back({{"point", i},
                      {a.name, pt.a},
                      {b.name, pt.b},
                      {"bound", std::isfinite(pt.level) ? nlohmann::json(pt.level) : nlohmann::json("none")},
                      {"dominated", pt.dominated},
                      {"knee", static_cast<int>(i) == front.knee},
                      {"breaks_bound", !pt.broken.empty()},
                      {"broken_bounds", pt.broken},
                      {"search", pt.search},
                      {"repeats", pt.repeats >= 0 ? nlohmann::json(pt.repeats) : nlohmann::json(nullptr)},
                      {"gains", g}});
  }
  const std::string csv_path = Beside(out, ".front.csv");
  WriteTextAtomically(csv_path, csv.str());
  WriteJson(Beside(out, ".front.json"),
            {{"a", a.name},
             {"b", b.name},
             {"knee", front.knee},
             {"method", "epsilon-constraint: minimise a with the aggregate of b bounded"},
             {"points_breaking_their_bound", BrokenPoints(front)},
             {"complete", front.defect.empty()},
             {"trade_off", !front.no_trade_off},
             {"points", points}});
  const fs::path png(Beside(out, ".front.png"));
  const std::string dir = png.parent_path().empty() ? "." : png.parent_path().string();
  const TempDataFile file(dir, png.stem().string(), data.str());
  const std::string src = GnuplotQuote(file.path());
  const std::string broken_text = broken.str();
  const TempDataFile broken_file(dir, png.stem().string() + ".broken", broken_text.empty() ? "nan nan 0\n" : broken_text);
  const std::string bsrc = GnuplotQuote(broken_file.path());
  std::ostringstream knee;
  if (front.knee >= 0) {
    const auto& k = front.points[static_cast<std::size_t>(front.knee)];
    knee << "set label 1 'knee' at " << k.b << "," << k.a << " point pt 7 ps 2 lc rgb '#d62728' offset 1,1\n";
  }
  RenderFigures(dir, {{png.filename().string(),
                       "set title 'trade-off front (epsilon-constraint)'\nset xlabel " +
                           GnuplotLiteral(std::string(b.name) + " [" + b.unit + "]") + "\nset ylabel " +
                           GnuplotLiteral(std::string(a.name) + " [" + a.unit + "]") + "\n" + knee.str() +
                           "plot " + src + " u 1:2 w lp pt 7 lw 2 t 'non-dominated tuned sets', " + src +
                           " u 1:2:(sprintf('%d', $3)) w labels offset 0,1 notitle" +
                           (broken_text.empty() ? std::string()
                                                : ", " + bsrc +
                                                      " u 1:2 w p pt 2 ps 3 lw 3 lc rgb '#d62728' t 'breaks its bound'")}});
}

void PrintTuneSummary(const TuneArgs& args, const PreparedTune& job, const TuneOutcome& run,
                      const std::string& trace, const std::string& png) {
  const tuning::TuneSummary& summary = run.summary;
  const auto& o = job.cfg.options;
  std::cout << "tuned " << job.loaded.scenario.name << " (" << summary.members << " members, seed "
            << o.search.seed << ", " << o.objective.Text() << ")\n";
  if (!job.candidates.empty()) {
    for (const auto& c : run.laws.candidates)
      std::cout << "  law:          " << c.law << ": objective "
                << (c.tune.best_runs.empty() ? std::string("(stopped)") : std::to_string(c.tune.best_score.penalised))
                << (c.seeded_from.empty() ? "" : ", started also from the " + c.seeded_from + " optimum") << " ("
                << c.tune.search.evaluations << " evaluations)\n";
    std::cout << "  recommended:  " << run.laws.reason << "\n";
  }
  if (!job.nested.empty()) {
    const auto& inner = run.laws.candidates[0].tune;
    std::cout << "  nested:       " << job.nested[0] << " tuned first (" << inner.search.evaluations
              << " evaluations), objective "
              << (inner.best_runs.empty() ? std::string("(stopped)") : FormatNumber(inner.best_score.penalised, 4))
              << (run.inner_only ? "; stopped before " + job.nested[1] + " was searched"
                                 : "; " + job.nested[1] + " started also from its optimum")
              << "\n";
  }
  if (job.adversarial)
    std::cout << "  adversarial:  " << run.rounds.rounds.size() << " rounds, gains of round "
              << run.rounds.chosen << "; " << run.rounds.stop_reason << "\n";
  if (job.pareto) {
    std::cout << "  front:        " << run.front.points.size() << " points, knee = point " << run.front.knee
              << " (" << Beside(args.out, ".front.csv") << "), by increasing " << tuning::kMetrics[job.front_options.b].name
              << "; the front searches' numbers are its search column\n";
    if (run.front.no_trade_off)
      std::cout << "  note:         no trade-off: the set of least " << tuning::kMetrics[job.front_options.a].name
                << " has no more " << tuning::kMetrics[job.front_options.b].name << " than the set of least "
                << tuning::kMetrics[job.front_options.b].name << " on these members; no bounded point was searched\n";
    for (std::size_t i = 0; i < run.front.points.size(); ++i)
      if (run.front.points[i].repeats >= 0)
        std::cout << "  note:         front point " << i << " repeats point " << run.front.points[i].repeats
                  << " (same " << tuning::kMetrics[job.front_options.a].name << " and " << tuning::kMetrics[job.front_options.b].name
                  << ": its bound did not bind)\n";
    for (int i : BrokenPoints(run.front))
      for (const std::string& b : run.front.points[static_cast<std::size_t>(i)].broken)
        std::cout << "  warning:      front point " << i << (i == run.front.knee ? " (the knee)" : "")
                  << " breaks its bound: " << b << "\n";
  }
  std::string front;
  if (job.pareto)
    for (const char* suffix : {".front.csv", ".front.json", ".front.png"}) front += ", " + Beside(args.out, suffix);
  int evaluations = 0;
  for (const auto& records : run.jobs) evaluations += static_cast<int>(records.size());
  if (run.jobs.size() > 1)
    std::cout << "  evaluations:  " << evaluations << " in all over " << run.jobs.size()
              << " searches (each searches with the whole --budget); the best cost line counts the last\n";
  std::cout << summary.Report() << "  wrote:        " << args.out << ", " << trace << ", " << png << front
            << (args.report.empty() ? "" : ", " + args.report)
            << (args.job.checkpoint.empty() ? "" : ", " + args.job.checkpoint) << "\n";
}

}  // namespace

int RunTune(const TuneArgs& args) {
  const TuneOptions& opt = args.job;
  cluster::SetRecovery(opt.checkpoint.empty()
                           ? "the job keeps nothing (--checkpoint FILE keeps its evaluations); run it again"
                           : "the checkpoint keeps the evaluations it recorded before (resume with --resume)");
  // Every output against every input first, before any input is read;
  // then everything about the input, before anything is written.
  if (args.out.empty()) throw InputError("--out: a path for the gain set is required");
  const std::string trace = args.trace.empty() ? Beside(args.out, ".trace.csv") : args.trace;
  OutputPath figure{args.trace.empty() ? "--out" : "--trace", TraceFigure(trace)};
  figure.implied_by = args.trace.empty() ? args.out : args.trace;
  std::vector<OutputPath> written = {{"--out", args.out}, {"--trace", trace}, figure, {"--checkpoint", opt.checkpoint},
                                     {"--report", args.report}};
  if (args.trace.empty()) written[1].flag = "--out", written[1].implied_by = args.out;
  if (!opt.pareto.empty())
    for (const char* suffix : {".front.csv", ".front.json", ".front.png"}) {
      written.push_back({"--out", Beside(args.out, suffix)});
      written.back().implied_by = args.out;
    }
  std::vector<InputPath> inputs = ScenarioInputs(opt.request);
  inputs.push_back({"--config", opt.config});
  CheckOutputs(written, inputs);
  const StopOnSignal signals;
  const TuneSummary s = TuneJob(opt, TerminalHooks(args.quiet, signals.flag()));
  const PreparedTune& job = s.job;
  const TuneOutcome& run = s.run;

  // Outputs: gain set with its evidence and its conditions, trace and its
  // plot, the front (the job wrote the checkpoint).
  OutputTransaction outputs;  // every output, or none
  const nlohmann::json gain_file = s.Document(args.out);
  WriteJson(args.out, gain_file);
  const std::string png = TraceFigure(trace);
  const std::vector<std::vector<tuning::EvalRecord>> traced = s.Traced();
  const tuning::ParameterMap trace_map = s.TraceMap();
  WriteTrace(trace, png, trace_map.names(), trace_map.lower(), trace_map.upper(), traced, s.TraceLabel());
  if (job.pareto) WriteFront(args.out, run.front, job.front_options);
  if (!args.report.empty()) {
    ReportInputs page;
    page.gains = gain_file;
    page.gains_path = args.out;
    // The trace as written above (its file appears at the commit).
    int k = 0;
    for (std::size_t j = 0; j < traced.size(); ++j) {
      double best = 0.0;
      for (std::size_t i = 0; i < traced[j].size(); ++i) {
        const auto& rec = traced[j][i];
        if (i == 0 || rec.value.penalised < best) best = rec.value.penalised;
        page.trace.push_back({static_cast<double>(++k), static_cast<double>(j), static_cast<double>(rec.stage),
                              rec.time_s, rec.value.cost, rec.value.penalised, best});
      }
    }
    WriteJobReport(args.report, "tune", page);
  }
  outputs.Commit();

  const bool interrupted = signals.signal() != 0;
  if (!args.quiet) PrintTuneSummary(args, job, run, trace, png);
  if (!run.front.defect.empty()) {
    // The points finished before the defect are written; the defect is ours.
    std::cerr << "asmc: internal error: " << run.front.defect << "\n  This is a defect of asmc " << ASMC_VERSION
              << ", not of the input; the front's " << run.front.points.size()
              << " finished points are written. To report it, give this message and the command line.\n";
    return kExitInternal;
  }
  if (interrupted) {
    std::cerr << "asmc: tuning stopped by " << signals.SignalName()
              << "; the best gains so far and the checkpoint are written"
              << (opt.checkpoint.empty() ? " (no --checkpoint given, so only the gains)" : "") << "\n";
    return signals.ExitStatus();
  }
  return kExitOk;
}

}  // namespace asmc::app
