/// `asmc tune`: robust tuning of the ASMC gains across an ensemble of
/// uncertain plants, with progress, checkpoints, resume and clean stops.

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "cli/errors.h"
#include "cli/file_io.h"
#include "cli/gains_io.h"
#include "cli/plot.h"
#include "cli/run_output.h"
#include "cli/tune_config.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};

extern "C" void OnSignal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

std::string Stem(const std::string& out) {
  const fs::path p(out);
  return (p.parent_path() / p.stem()).string();
}

nlohmann::json RecordToJson(const tuning::EvalRecord& r) {
  return {{"x", r.x},
          {"cost", r.value.cost},
          {"penalised", r.value.penalised},
          {"g", r.value.constraints},
          {"stage", r.stage},
          {"t", r.time_s}};
}

tuning::EvalRecord RecordFromJson(const nlohmann::json& j) {
  tuning::EvalRecord r;
  r.x = j.at("x").get<std::vector<double>>();
  r.value.cost = j.at("cost").get<double>();
  r.value.penalised = j.at("penalised").get<double>();
  r.value.constraints = j.at("g").get<std::vector<double>>();
  r.stage = j.at("stage").get<int>();
  r.time_s = j.at("t").get<double>();
  return r;
}

struct Checkpoint {
  std::string scenario_name, scenario_fp, job_fp;
  std::vector<tuning::EvalRecord> records;
  double elapsed = 0.0;
};

void WriteCheckpoint(const std::string& path, const Checkpoint& c) {
  nlohmann::json j;
  j["format"] = "asmc-tune-checkpoint/1";
  j["scenario"] = c.scenario_name;
  j["scenario_fingerprint"] = c.scenario_fp;
  j["job_fingerprint"] = c.job_fp;
  j["elapsed_s"] = c.elapsed;
  j["evaluations"] = nlohmann::json::array();
  for (const auto& r : c.records) j["evaluations"].push_back(RecordToJson(r));
  WriteTextAtomically(path, j.dump() + "\n");
}

Checkpoint ReadCheckpoint(const std::string& path) {
  const std::string text = ReadTextFile(path, "checkpoint");
  Checkpoint c;
  try {
    const auto j = nlohmann::json::parse(text);
    if (j.value("format", "") != "asmc-tune-checkpoint/1")
      throw MakeInputError(path, "not an asmc tuning checkpoint (format 'asmc-tune-checkpoint/1' expected)");
    c.scenario_name = j.at("scenario").get<std::string>();
    c.scenario_fp = j.at("scenario_fingerprint").get<std::string>();
    c.job_fp = j.at("job_fingerprint").get<std::string>();
    c.elapsed = j.at("elapsed_s").get<double>();
    for (const auto& r : j.at("evaluations")) c.records.push_back(RecordFromJson(r));
  } catch (const nlohmann::json::exception& e) {
    throw MakeInputError(path, std::string("damaged checkpoint: ") + e.what());
  }
  return c;
}

/// Progress on stderr: a bar when it is a terminal, else one line per improvement.
class Progress {
 public:
  Progress(int budget, bool quiet) : budget_(budget), quiet_(quiet), tty_(::isatty(2) != 0) {}

  void Update(const tuning::EvalRecord& r, const tuning::SearchResult& so_far, double fresh_rate) {
    if (quiet_) return;
    const bool improved = so_far.best_index == so_far.evaluations - 1;
    const int done = so_far.evaluations;
    const double left = fresh_rate > 0.0 ? (budget_ - done) / fresh_rate : 0.0;
    if (tty_) {
      const auto now = std::chrono::steady_clock::now();
      if (!improved && done < budget_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
      last_draw_ = now;
      const int width = 30;
      const int filled = budget_ > 0 ? width * done / budget_ : width;
      std::fprintf(stderr, "\r[%s%s] %d/%d  best %.5g  %.1f eval/s  %.0f s left   ",
                   std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done, budget_,
                   so_far.best.penalised, fresh_rate, left);
      std::fflush(stderr);
    } else if (improved) {
      std::fprintf(stderr, "tune: evaluation %d/%d (stage %d, t = %.1f s): best %.6g\n", done, budget_,
                   r.stage, r.time_s, so_far.best.penalised);
    }
  }

  void Finish() {
    if (!quiet_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  int budget_;
  bool quiet_;
  bool tty_;
  std::chrono::steady_clock::time_point last_draw_{};
};

nlohmann::json ScoreToJson(const tuning::Score& s, const tuning::ObjectiveSpec& spec) {
  nlohmann::json breakdown;
  for (int j = 0; j < tuning::kMetricCount; ++j) {
    breakdown[tuning::kMetricNames[j]] = {{"weight", spec.weights[j]},
                                          {"mean", s.mean[j]},
                                          {"contribution", s.contribution[j]},
                                          {"unit", tuning::kMetricUnits[j]}};
  }
  return {{"value", s.penalised},
          {"cost", s.cost},
          {"constraints", s.constraints},
          {"diverged_members", s.diverged},
          {"breakdown_of_mean", breakdown}};
}

void WriteTrace(const std::string& csv_path, const std::string& png_path,
                const tuning::TuneSummary& summary) {
  std::ostringstream os;
  os.precision(17);
  os << "evaluation,stage,time_s,cost,penalised,best";
  for (const auto& n : summary.variable_names) os << "," << n;
  os << "\n";
  double best = 0.0;
  std::ostringstream data;
  data.precision(10);
  for (std::size_t k = 0; k < summary.search.records.size(); ++k) {
    const auto& r = summary.search.records[k];
    best = k == 0 ? r.value.penalised : std::min(best, r.value.penalised);
    os << k + 1 << "," << r.stage << "," << r.time_s << "," << r.value.cost << "," << r.value.penalised << ","
       << best;
    for (double x : r.x) os << "," << x;
    os << "\n";
    data << k + 1 << " " << r.value.penalised << " " << best << " " << r.stage << "\n";
  }
  WriteTextAtomically(csv_path, os.str());
  const fs::path png(png_path);
  const std::string dir = png.parent_path().empty() ? "." : png.parent_path().string();
  const TempDataFile file(dir, "trace", data.str());
  const std::string src = GnuplotQuote(file.path());
  RenderFigures(
      dir,
      {{png.filename().string(),
        "set title 'tuning convergence'\nset xlabel 'evaluation'\nset ylabel 'objective'\nset logscale y\n"
        "plot " +
            src + " u 1:2:(($4)+1) w p pt 7 ps 0.4 lc variable t 'candidate (colour: stage)', " + src +
            " u 1:3 w steps lw 2 lc rgb '#000000' t 'best so far'"}});
}

}  // namespace

int RunTune(const TuneArgs& args) {
  // Everything about the input is checked before anything is written.
  if (args.out.empty()) throw InputError("--out: a path for the gain set is required");
  if (args.resume && args.checkpoint.empty())
    throw InputError("--resume: needs --checkpoint FILE to resume from");
  const LoadedScenario loaded = LoadScenario(args.request);
  const Scenario& sc = loaded.scenario;

  TuneConfig cfg = DefaultTuneConfig();
  Provenance prov;
  if (!args.config.empty()) ApplyTuneConfigFile(args.config, cfg, prov);
  auto& o = cfg.options;
  if (!args.algorithm.empty()) o.search.algorithm = args.algorithm, prov["search.algorithm"] = "--algorithm";
  if (args.budget != -1) {
    if (args.budget < 1)
      throw InputError("--budget: must be at least 1 evaluation (got " + std::to_string(args.budget) + ")");
    o.search.budget = args.budget;
  }
  if (args.ensemble != -1) {
    if (args.ensemble < 1)
      throw InputError("--ensemble: must be at least 1 member (got " + std::to_string(args.ensemble) + ")");
    o.ensemble.size = args.ensemble;
  }
  if (args.seed != -1) {
    if (args.seed < 0) throw InputError("--seed: must be a whole number >= 0");
    o.search.seed = static_cast<std::uint64_t>(args.seed);
  }
  if (!args.objective.empty()) {
    try {
      o.objective = tuning::ParseObjectiveSpec(args.objective, o.objective);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--objective: ") + e.what());
    }
  }
  if (args.threads != -1) {
    if (args.threads < 0) throw InputError("--threads: must be >= 0 (0 = all cores)");
    o.threads = args.threads;
  }
  if (args.max_time != -1) {
    if (!(args.max_time >= 0.0)) throw InputError("--max-time: must be a number of seconds >= 0");
    o.search.max_time = args.max_time;
  }
  o.ensemble.seed = o.search.seed;
  o.ensemble.box = sc.ensemble.box;
  o.ensemble.gaussian = sc.ensemble.gaussian;  // an identified estimate, when --plant gives one
  ResolveFixedFromScenario(cfg, sc.controller);
  if (std::string m = o.Validate(); !m.empty()) {
    std::string key = m.substr(0, m.find(':'));
    const auto where = prov.find(key);
    const std::string source = key == "search.algorithm" && !args.algorithm.empty() ? "--algorithm"
                               : where != prov.end()                                ? where->second
                               : args.config.empty()                                ? "tuning defaults"
                                                                                    : args.config;
    throw MakeInputError(source, m);
  }

  const nlohmann::json scenario_json = ScenarioToJson(sc);
  const nlohmann::json job_json = TuneOptionsToJson(o);
  Checkpoint ck;
  ck.scenario_name = sc.name;
  ck.scenario_fp = Fingerprint(scenario_json);
  ck.job_fp = Fingerprint(job_json);
  std::vector<tuning::EvalRecord> replay;
  double time_offset = 0.0;
  if (args.resume) {
    const Checkpoint old = ReadCheckpoint(args.checkpoint);
    if (old.scenario_fp != ck.scenario_fp)
      throw MakeInputError(args.checkpoint, "made for scenario '" + old.scenario_name +
                                                "' with other settings, not for this scenario ('" + sc.name +
                                                "'); resume needs the same scenario");
    if (old.job_fp != ck.job_fp)
      throw MakeInputError(
          args.checkpoint,
          "made with other tuning options (seed, budget, algorithm, objective, bounds or ensemble); "
          "resume needs the same ones");
    replay = old.records;
    time_offset = old.elapsed;
  }

  tuning::Tuner tuner(sc, o);
  g_stop = false;
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  tuner.stop_flag = &g_stop;

  Progress progress(o.search.budget, args.quiet);
  const auto t0 = std::chrono::steady_clock::now();
  auto last_checkpoint = t0;
  int fresh = 0;
  tuner.on_evaluation = [&](const tuning::EvalRecord& r, const tuning::SearchResult& so_far) {
    if (so_far.evaluations > so_far.replayed) ++fresh;
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.Update(r, so_far, dt > 0 ? fresh / dt : 0.0);
    if (!args.checkpoint.empty() &&
        std::chrono::steady_clock::now() - last_checkpoint > std::chrono::seconds(5)) {
      ck.records = so_far.records;
      ck.elapsed = r.time_s;
      WriteCheckpoint(args.checkpoint, ck);
      last_checkpoint = std::chrono::steady_clock::now();
    }
  };

  tuning::TuneSummary summary;
  try {
    summary = tuner.Run(replay, time_offset);
  } catch (const std::runtime_error& e) {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    progress.Finish();
    if (args.resume) throw MakeInputError(args.checkpoint, e.what());
    throw;
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  progress.Finish();

  // Outputs: gain set with its evidence, trace and its plot, checkpoint.
  nlohmann::json j = GainsToJson(GainsOf(summary.best));
  j["controller_type"] = ToString(summary.best.type);
  j["scenario"] = sc.name;
  j["scenario_source"] = loaded.source;
  j["scenario_fingerprint"] = ck.scenario_fp;
  j["objective"] = ScoreToJson(summary.best_score, o.objective);
  j["objective"]["spec"] = o.objective.Text();
  j["objective"]["aggregate"] = o.objective.AggregateText();
  j["objective"]["start_value"] = summary.start_score.penalised;
  j["ensemble"] = EnsembleToJson(o.ensemble);
  j["ensemble"]["members"] = summary.members;
  j["seed"] = o.search.seed;
  j["algorithm"] = {{"requested", o.search.algorithm}, {"stages", summary.search.stage_algorithms}};
  j["evaluations"] = summary.search.evaluations;
  j["replayed_evaluations"] = summary.search.replayed;
  j["stop_reason"] = summary.search.stop_reason;
  j["wall_time_s"] = time_offset + summary.search.wall_time_s;
  j["evaluations_per_second"] = summary.EvaluationsPerSecond();
  j["simulated_steps_per_second"] = summary.StepsPerSecond();
  j["threads"] = o.threads;
  j["version"] = std::string("asmc ") + ASMC_VERSION;
  j["tuning"] = job_json;
  nlohmann::json vars;
  for (std::size_t k = 0; k < summary.variable_names.size(); ++k)
    vars[summary.variable_names[k]] = {{"value", summary.search.best_x[k]},
                                       {"lower", tuner.map().lower()[k]},
                                       {"upper", tuner.map().upper()[k]}};
  j["decision_variables"] = vars;
  WriteJson(args.out, j);
  const std::string trace = args.trace.empty() ? Stem(args.out) + ".trace.csv" : args.trace;
  const std::string png =
      (fs::path(trace).parent_path() / (fs::path(trace).stem().string() + ".png")).string();
  WriteTrace(trace, png, summary);
  if (!args.checkpoint.empty()) {
    ck.records = summary.search.records;
    ck.elapsed = time_offset + summary.search.wall_time_s;
    WriteCheckpoint(args.checkpoint, ck);
  }

  if (!args.quiet || summary.search.interrupted) {
    std::cout << "tuned " << sc.name << " (" << o.ensemble.size << " members"
              << (o.ensemble.corners ? " + 32 corners" : "") << ", seed " << o.search.seed << ", "
              << o.objective.Text() << ")\n"
              << summary.Report() << "  wrote:        " << args.out << ", " << trace << ", " << png
              << (args.checkpoint.empty() ? "" : ", " + args.checkpoint) << "\n";
  }
  if (summary.search.interrupted) {
    const int sig = g_signal.load();
    std::cerr << "asmc: tuning stopped by " << (sig == SIGTERM ? "SIGTERM" : "SIGINT")
              << "; the best gains so far and the checkpoint are written"
              << (args.checkpoint.empty() ? " (no --checkpoint given, so only the gains)" : "") << "\n";
    return 128 + (sig ? sig : SIGINT);
  }
  return kExitOk;
}

}  // namespace asmc::app
