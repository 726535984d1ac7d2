/// `asmc identify`: the front end of the identify job (app/identify.h):
/// params.json, the figures of the fit, the report and the summary it
/// prints. Built into the identify module with the job.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/identify.h"
#include "app/identify_module.h"
#include "app/run_output.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "cli/plot.h"
#include "cli/report.h"
#include "cli/terminal.h"
#include "core/format.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;
using ident::kParamCount;
using ident::kParamNames;

void PlotFit(const std::string& dir, const std::string& file, const std::string& title,
             const ident::WheelLog& log, const ident::FitReport& fit, const ident::FitReport& restarted,
             double horizon) {
  std::ostringstream data;
  data.precision(9);
  for (std::size_t k = 0; k < log.size(); ++k)
    data << log.t[k] << ' ' << log.omega[0][k] << ' ' << fit.simulated[0][k] << ' ' << log.omega[1][k] << ' '
         << fit.simulated[1][k] << ' ' << restarted.simulated[0][k] << ' ' << restarted.simulated[1][k]
         << '\n';
  const TempDataFile tmp(dir, fs::path(file).stem().string(), data.str());
  const std::string src = GnuplotQuote(tmp.path());
  char sub[2][160];
  for (int i = 0; i < 2; ++i)
    std::snprintf(sub[i], sizeof sub[i], "wheel %d: free-run fit %.1f %%, restarted every %.3g s %.1f %%",
                  i + 1, fit.fit_percent[i], horizon, restarted.fit_percent[i]);
  char label[64];
  std::snprintf(label, sizeof label, "restarted every %.3g s", horizon);
  const std::string lab = GnuplotQuote(label);
  RenderFigures(
      dir, {{file, "set multiplot layout 2,1 title " + GnuplotLiteral(title) +
                       "\nset ylabel 'omega_1 [rad/s]'\n"
                       "set title " +
                       GnuplotQuote(sub[0]) + "\nplot " + src + " u 1:2 w l lc rgb '#777777' t 'measured', " +
                       src + " u 1:3 w l lw 2 lc rgb '#d62728' t 'free run', " + src +
                       " u 1:6 w l lw 1 lc rgb '#1f77b4' t " + lab +
                       "\nset xlabel 't [s]'\n"
                       "set ylabel 'omega_2 [rad/s]'\nset title " +
                       GnuplotQuote(sub[1]) + "\nplot " + src + " u 1:4 w l lc rgb '#777777' t 'measured', " +
                       src + " u 1:5 w l lw 2 lc rgb '#d62728' t 'free run', " + src +
                       " u 1:7 w l lw 1 lc rgb '#1f77b4' t " + lab + "\nunset multiplot"}});
}

std::vector<std::string> PlotFits(const std::string& dir, const LogSplit& data, const Simulations& sim,
                                  double horizon) {
  std::vector<std::string> figures;
  if (dir.empty()) return figures;
  EnsureDirectory(dir);
  PlotFit(dir, "fit-training.png", "training data: " + fs::path(data.fit.front().name).filename().string(),
          data.fit.front(), sim.train, sim.train_restarted, horizon);
  figures.push_back((fs::path(dir) / "fit-training.png").string());
  for (std::size_t k = 0; k < sim.held_out.size(); ++k) {
    const std::string file = "fit-validation-" + std::to_string(k + 1) + ".png";
    PlotFit(dir, file, "held-out: " + fs::path(data.held_out[k].name).filename().string(), data.held_out[k],
            sim.held_out[k], sim.held_out_restarted[k], horizon);
    figures.push_back((fs::path(dir) / file).string());
  }
  return figures;
}

/// A number, or null where it is not finite (a diverged prediction).
void PrintPredictions(const LogSplit& data, const Simulations& sim) {
  const auto& logs = sim.predicted_on_training ? data.fit : data.held_out;
  std::cout << "  k-step-ahead prediction on " << (sim.predicted_on_training ? "the training" : "held-out")
            << " data, fit % (persistence: holding the last measured speed):\n";
  char line[256];
  for (const auto& p : sim.pooled) {
    std::snprintf(line, sizeof line,
                  "    %3d samples (%.3g s), pooled over %zu log(s) and both wheels: model %s, persistence "
                  "%.1f %%%s\n",
                  p.horizon, p.seconds, logs.size(), Percent(p.FitPercent()).c_str(), p.PersistenceFitPercent(),
                  p.count == 0 ? " (no log is that long)" : "");
    std::cout << line;
  }
  for (std::size_t k = 0; k < logs.size(); ++k) {
    std::string row = "    " + fs::path(logs[k].name).filename().string() + ":";
    for (const auto& p : sim.predictions[k]) {
      if (std::isfinite(p.FitPercent()))
        std::snprintf(line, sizeof line, " k=%d %.1f/%.1f %%", p.horizon, p.FitPercent(),
                      p.PersistenceFitPercent());
      else
        std::snprintf(line, sizeof line, " k=%d diverges/%.1f %%", p.horizon, p.PersistenceFitPercent());
      row += line;
    }
    std::cout << row << " (model/persistence)\n";
  }
}

/// Per free parameter: the local and the leave-one-log-out standard
/// errors, which one the interval uses, and what scaling it does to the
/// held-out prediction.
void PrintEvidence(const ident::Evidence& ev, const LogSplit& data, const std::string& out) {
  char line[320];
  if (ev.folds > 0) {
    std::string widened;
    for (const auto& p : ev.params)
      if (p.widened) {
        // Without a covariance (a rank-deficient fit) there is no local error to compare with.
        if (p.local_se > 0)
          std::snprintf(line, sizeof line, "%s%s (%.3g, %.2gx the local %.3g)", widened.empty() ? "" : ", ",
                        kParamNames[p.param], p.used_se, p.used_se / p.local_se, p.local_se);
        else
          std::snprintf(line, sizeof line, "%s%s (%.3g, no local error)", widened.empty() ? "" : ", ",
                        kParamNames[p.param], p.used_se);
        widened += line;
      }
    std::snprintf(line, sizeof line, "  spread: %d leave-one-%s-out refits (%zu failed)", ev.folds,
                  ev.blocks ? "block" : "log", ev.fold_notes.size());
    std::cout << line
              << (widened.empty() ? "; every local standard error is the wider, and the intervals use it\n"
                                  : "; the intervals use the spread (Student's t over the refits) where it is "
                                    "wider: " + widened + "\n");
    for (const auto& n : ev.fold_notes) std::cout << "    refit " << n << "\n";
    std::string outside, open;
    for (const auto& p : ev.params) {
      if (p.folds_outside > 0)
        outside += (outside.empty() ? "" : ", ") + std::string(kParamNames[p.param]) + " (" +
                   std::to_string(p.folds_outside) + " of " + std::to_string(p.fold_estimates.size()) + ")";
      if (p.refit_disagreement > ident::kRefitTolerance)
        open += (open.empty() ? "" : ", ") + std::string(kParamNames[p.param]) + " (" +
                FormatNumber(100.0 * p.refit_disagreement, 3) + " %)";
    }
    if (!outside.empty())
      std::cout << "  refits beyond that interval, which is widened to hold each: " << outside << "\n";
    if (!open.empty())
      std::cout << "  refits further than " << FormatNumber(100.0 * ident::kRefitTolerance, 3)
                << " % from the estimate, so not determined: " << open << "\n";
  } else if (data.fit.size() < 2) {
    std::cout << "  spread: one training log too short to cut into blocks; the intervals are local and hold "
                 "only inside this model at this minimum\n";
  }
  if (ev.diverged) {
    std::snprintf(line, sizeof line,
                  "  sensitivity: the estimate's own %d-sample predictions diverge on the held-out data: no "
                  "parameter is borne out by these data (all reported not determined)\n",
                  ev.horizon);
    std::cout << line;
  } else if (ev.horizon > 0) {
    // Each by its own reason: the prediction moves too little, or (above)
    // the refits fall beyond its interval.
    std::string undetermined;
    for (const auto& p : ev.params)
      if (!p.determined) {
        if (p.fit_change >= ev.threshold_points)
          std::snprintf(line, sizeof line, "%s%s (moves it %.2g points, but its refits disagree by %.2g %%)",
                        undetermined.empty() ? "" : ", ", kParamNames[p.param], p.fit_change,
                        100.0 * p.refit_disagreement);
        else
          std::snprintf(line, sizeof line, "%s%s (%.2g points)", undetermined.empty() ? "" : ", ",
                        kParamNames[p.param], p.fit_change);
        undetermined += line;
      }
    std::snprintf(line, sizeof line,
                  "  sensitivity: a parameter is determined when scaling it by %.3gx or %.3gx moves the %d-sample "
                  "prediction (fit %.1f %%) by %.3g points or more; ",
                  ev.scales[0], ev.scales[1], ev.horizon, ev.base_fit, ev.threshold_points);
    std::cout << line << (undetermined.empty() ? "every parameter is\n"
                                               : "not determined by these data: " + undetermined + "\n");
    // The robot as identified so far, at the logs' own rate; its limits are in the file.
    if (!undetermined.empty())
      std::cout << "  an input that determines them: asmc excite --plant " << out << " --rate "
                << FormatNumber(1.0 / data.fit.front().dt, 4)
                << " --duration 60 --out excitation.csv (docs/identification.md, \"Input design\")\n";
  }
}

void PrintSummary(const std::string& out, const IdentifyConfig& cfg, const ident::IdentResult& r,
                  const LogSplit& data, const Simulations& sim, const ident::Evidence& evidence) {
  std::cout << "identified from " << data.fit.size() << " log(s), " << data.samples << " samples, "
            << ToString(r.method) << ", "
            << (cfg.ident.mode == ident::Parametrisation::kBase ? "base" : "physical") << " parameters\n";
  for (const auto& n : data.notes) std::cout << "  log: " << n << "\n";
  char line[384];
  for (std::size_t a = 0; a < r.free.size(); ++a) {
    const int p = r.free[a];
    const char* unit = ident::ParamUnit(p).c_str();
    const ident::ParameterEvidence& e = evidence.params[a];
    const std::string mark = std::string(e.widened && r.has_covariance ? "  (spread)" : "") +
                             (e.determined ? "" : "  not determined by these data");
    if (r.has_covariance)
      std::snprintf(line, sizeof line, "  %-12s %12.6g +- %-10.3g [%s]  95 %%: [%.6g, %.6g]%s\n",
                    kParamNames[p], r.theta[p], r.std_error[a], unit, r.theta[p] - 1.96 * r.std_error[a],
                    r.theta[p] + 1.96 * r.std_error[a], mark.c_str());
    else
      std::snprintf(line, sizeof line, "  %-12s %12.6g  (not determined)  [%s]\n", kParamNames[p], r.theta[p],
                    unit);
    std::cout << line;
  }
  std::snprintf(line, sizeof line, "  residual sigma %.4g %s, condition number %.3g, %d iterations, %.2f s",
                r.sigma, r.method == ident::Method::kEquationError ? "N m" : "rad/s", r.condition_number,
                r.iterations, r.solve_time_s);
  std::cout << line;
  if (r.method == ident::Method::kBoth || r.method == ident::Method::kPredictionError)
    std::snprintf(line, sizeof line, " (after equation error, %.2f s, its start)\n", r.ee_time_s);
  else if (r.method == ident::Method::kOutputError)
    std::snprintf(line, sizeof line, " (started from the given values; equation error checked excitation, %.2f s)\n",
                  r.ee_time_s);
  else
    std::snprintf(line, sizeof line, "\n");
  std::cout << line;
  for (const auto& n : r.notes) std::cout << "  note: " << n << "\n";
  if (!r.minima.empty()) {
    std::string costs;
    int failed = 0;
    for (const auto& m : r.minima) {
      if (m.failed) {
        ++failed;
        continue;
      }
      std::snprintf(line, sizeof line, "%s%.6g (%s)", costs.empty() ? "" : ", ", m.cost, m.start.c_str());
      costs += line;
    }
    std::snprintf(line, sizeof line, "  output-error minima: %zu start(s), %d distinct, %d failed; costs ",
                  r.minima.size(), r.distinct_minima, failed);
    std::cout << line << costs << "\n";
  }
  PrintEvidence(evidence, data, out);
  for (std::size_t k = 0; k < sim.held_out.size(); ++k) {
    const ident::FitReport &f = sim.held_out[k], &h = sim.held_out_restarted[k];
    if (f.diverged)
      std::snprintf(line, sizeof line, "  held-out %s: the simulated speeds diverge\n",
                    data.held_out[k].name.c_str());
    else
      std::snprintf(line, sizeof line,
                    "  held-out %s: free-run fit %.1f %% / %.1f %%, restarted every %.3g s %.1f %% / %.1f %% "
                    "(holding the speed: %.1f %% / %.1f %%)\n",
                    data.held_out[k].name.c_str(), f.fit_percent[0], f.fit_percent[1], cfg.restart_every,
                    h.fit_percent[0], h.fit_percent[1], h.persistence_fit_percent[0],
                    h.persistence_fit_percent[1]);
    std::cout << line;
  }
  PrintPredictions(data, sim);
  std::cout << "  wrote " << out << "\n";
}

}  // namespace

int RunIdentifyCommand(const IdentifyArgs& args) {
  const IdentifyOptions& job = args.job;
  if (job.logs.empty()) throw InputError("identify: give at least one log file");
  if (args.out.empty()) throw InputError("--out: a path for params.json is required");
  std::vector<InputPath> inputs = ScenarioInputs(job.request);
  inputs.push_back({"--config", job.config});
  for (const std::string& log : job.logs) inputs.push_back({"log argument", log});
  for (const std::string& log : SplitList(job.validate_on)) inputs.push_back({"--validate-on", log});
  CheckOutputs({{"--out", args.out}, {"--plot", args.plot_dir, true}, {"--report", args.report}}, inputs);
  const IdentifySummary s = IdentifyJob(job, TerminalHooks(args.quiet));
  OutputTransaction outputs;  // every output, or none
  const nlohmann::json params = s.Document(PlotFits(args.plot_dir, s.data, s.sim, s.cfg.restart_every));
  WriteJson(args.out, params);
  {
    ReportInputs page;
    page.params = params;
    WriteJobReport(args.report, "identify", page);
  }
  outputs.Commit();
  if (!args.quiet) PrintSummary(args.out, s.cfg, s.result, s.data, s.sim, s.evidence);
  return kExitOk;
}

}  // namespace asmc::app

const asmc::app::IdentifyModule* asmc_identify_module(void) {
  static const asmc::app::IdentifyModule m{asmc::app::kIdentifyModuleAbi, sizeof(asmc::app::IdentifyArgs),
                                           &asmc::app::RunIdentifyCommand, &asmc::app::IdentifyDefaultsHere,
                                           &asmc::app::ConfiguredRobotHere, &asmc::app::IdentifyJob};
  return &m;
}
