#include "cli/job_io.h"

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <utility>

#include "cli/errors.h"
#include "cli/file_io.h"
#include "cli/plot.h"
#include "cli/tune_config.h"
#include "core/stop.h"

namespace asmc::app {
namespace {

namespace fs = std::filesystem;

/// Version 4 carries a checksum over its content (the 64-bit FNV-1a hash of
/// the document without the "checksum" key). Version 3 hashed with a wrong
/// offset basis; its files are refused by name.
constexpr const char* kCheckpointFormat = "asmc-checkpoint/4";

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

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
struct sigaction g_old_int {}, g_old_term{};

extern "C" void OnStopSignal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

}  // namespace

void WriteCheckpoint(const std::string& path, const Checkpoint& c) {
  nlohmann::json j;
  j["format"] = kCheckpointFormat;
  j["kind"] = c.kind;
  j["scenario"] = c.scenario_name;
  j["scenario_fingerprint"] = c.scenario_fp;
  j["job_fingerprint"] = c.job_fp;
  j["elapsed_s"] = c.elapsed;
  j["jobs"] = nlohmann::json::array();
  for (const auto& job : c.jobs) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& r : job) list.push_back(RecordToJson(r));
    j["jobs"].push_back(list);
  }
  j["checksum"] = Fingerprint(j);
  WriteTextNow(path, j.dump() + "\n");
}

Checkpoint ReadCheckpoint(const std::string& path, const Checkpoint& expected) {
  const std::string text = ReadTextFile(path, "checkpoint", InputUse::kRewritten);
  Checkpoint c;
  auto j = ParseJsonText(text, path);
  try {
    if (j.is_object() && j.value("format", "") == "asmc-checkpoint/3")
      throw MakeInputError(path, "a checkpoint of an earlier asmc (format 'asmc-checkpoint/3', '" +
                                     std::string(kCheckpointFormat) +
                                     "' expected): its checksum and fingerprints are computed otherwise; run "
                                     "without --resume to start again");
    if (!j.is_object() || j.value("format", "") != kCheckpointFormat)
      throw MakeInputError(path, std::string("not an asmc checkpoint of this version (format '") + kCheckpointFormat +
                                     "' expected)");
    const std::string checksum = j.value("checksum", "");
    j.erase("checksum");
    if (checksum != Fingerprint(j))
      throw MakeInputError(path, "the checkpoint does not match its checksum (edited or damaged); run without "
                                 "--resume to start again");
    c.kind = j.at("kind").get<std::string>();
    c.scenario_name = j.at("scenario").get<std::string>();
    c.scenario_fp = j.at("scenario_fingerprint").get<std::string>();
    c.job_fp = j.at("job_fingerprint").get<std::string>();
    c.elapsed = j.at("elapsed_s").get<double>();
    for (const auto& job : j.at("jobs")) {
      c.jobs.emplace_back();
      for (const auto& r : job) c.jobs.back().push_back(RecordFromJson(r));
    }
  } catch (const nlohmann::json::exception& e) {
    throw MakeInputError(path, std::string("damaged checkpoint: ") + e.what());
  }
  if (c.kind != expected.kind)
    throw MakeInputError(path, "a checkpoint of asmc " + c.kind + ", not of asmc " + expected.kind);
  if (c.scenario_fp != expected.scenario_fp)
    throw MakeInputError(path, "made for scenario '" + c.scenario_name +
                                   "' with other settings, not for this scenario ('" + expected.scenario_name +
                                   "'); resume needs the same scenario");
  if (c.job_fp != expected.job_fp)
    throw MakeInputError(path,
                         "made with other options (seed, budget, algorithm, objective, bounds, ensemble, rounds or "
                         "front); resume needs the same ones");
  return c;
}

StopOnSignal::StopOnSignal() {
  g_stop = false;
  g_signal = 0;
  // The evaluation in flight watches the flag too and is given up, so the
  // job writes what it has at once: an MPI launcher sends SIGKILL a second
  // after SIGTERM.
  WatchStopFlag(&g_stop);
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopOnSignal::~StopOnSignal() {
  WatchStopFlag(nullptr);
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

const std::atomic<bool>* StopOnSignal::flag() const { return &g_stop; }
int StopOnSignal::signal() const { return g_signal.load(); }
int LastStopSignal() { return g_signal.load(); }
int StopOnSignal::ExitStatus() const { return 128 + (signal() ? signal() : SIGINT); }
const char* StopOnSignal::SignalName() const { return signal() == SIGTERM ? "SIGTERM" : "SIGINT"; }

Progress::Progress(std::string label, int budget, bool quiet, bool maximise)
    : meter_(std::move(label), "evaluations", budget, quiet), maximise_(maximise) {}

void Progress::Update(const tuning::EvalRecord& r, const tuning::SearchResult& so_far, int job) {
  if (job != job_) before_ += last_, job_ = job;  // the next search job
  last_ = so_far.evaluations;
  if (so_far.evaluations > so_far.replayed) ++fresh_;
  if (!meter_.Wanted()) return;
  char best[32];
  std::snprintf(best, sizeof best, "%.5g", maximise_ ? -so_far.best.penalised : so_far.best.penalised);
  const int done = before_ + so_far.evaluations;
  const bool changed = so_far.best_index == so_far.evaluations - 1 && best != shown_best_;
  if (changed) {
    meter_.Line("evaluation " + std::to_string(done) + " (stage " + std::to_string(r.stage) + "): best " + best);
    shown_best_ = best;
  }
  meter_.Set(done, std::string("best ") + best, fresh_, changed);
}

void Progress::Line(const std::string& text) { meter_.Line(text); }

void Progress::Finish() { meter_.Finish(); }

std::string Beside(const std::string& out, const std::string& suffix) {
  const fs::path p(out);
  return ((p.parent_path() / p.stem()).string()) + suffix;
}

std::string TraceFigure(const std::string& trace) {
  return (fs::path(trace).parent_path() / (fs::path(trace).stem().string() + ".png")).string();
}

void WriteTrace(const std::string& csv_path, const std::string& png_path, const std::vector<std::string>& names,
                const std::vector<double>& lower, const std::vector<double>& upper,
                const std::vector<std::vector<tuning::EvalRecord>>& jobs, const std::string& job_label,
                bool maximise) {
  std::ostringstream os;
  os.precision(17);
  os << "evaluation," << job_label << ",stage,time_s,cost,penalised,best";
  for (const auto& n : names) os << "," << n;
  os << "\n";
  std::ostringstream data;
  data.precision(10);
  int k = 0;
  for (std::size_t job = 0; job < jobs.size(); ++job) {
    double best = 0.0;
    std::vector<double> best_x;
    for (std::size_t i = 0; i < jobs[job].size(); ++i) {
      const auto& r = jobs[job][i];
      const double v = maximise ? -r.value.penalised : r.value.penalised;
      if (i == 0 || (maximise ? v > best : v < best)) {
        best = v;
        best_x = r.x;
      }
      ++k;
      os << k << "," << job << "," << r.stage << "," << r.time_s << "," << (maximise ? -r.value.cost : r.value.cost)
         << "," << v << "," << best;
      for (double x : r.x) os << "," << x;
      os << "\n";
      // Columns: evaluation, value, best, colour, then the best point's
      // variables scaled to their ranges.
      data << k << " " << v << " " << best << " " << (job * 2 + r.stage) % 8 + 1;
      for (std::size_t j = 0; j < best_x.size(); ++j)
        data << " " << (upper[j] > lower[j] ? (best_x[j] - lower[j]) / (upper[j] - lower[j]) : 0.5);
      data << "\n";
    }
  }
  WriteTextAtomically(csv_path, os.str());
  const fs::path png(png_path);
  const std::string dir = png.parent_path().empty() ? "." : png.parent_path().string();
  const TempDataFile file(dir, png.stem().string(), data.str());
  const std::string src = GnuplotQuote(file.path());
  std::ostringstream vars;
  for (std::size_t j = 0; j < names.size(); ++j)
    vars << (j ? ", " : "") << src << " u 1:" << 5 + j << " w steps lw 2 lc rgb '" << DistinctColour(j)
         << "' dt " << (j < 10 ? 1 : 2) << " t " << GnuplotLiteral(names[j]);
  // The candidates' colours: one legend entry per search job and stage.
  std::ostringstream keys;
  std::set<std::pair<std::size_t, int>> shown;
  for (std::size_t job = 0; job < jobs.size(); ++job)
    for (const auto& r : jobs[job])
      if (shown.insert({job, r.stage}).second)
        keys << ", NaN w p pt 7 ps 1 lc " << (static_cast<int>(job) * 2 + r.stage) % 8 + 1 << " t "
             << GnuplotLiteral(job_label + " " + std::to_string(job) + ", stage " + std::to_string(r.stage));
  std::string plot = "set multiplot layout 2,1\nset title " +
                     GnuplotLiteral(std::string(maximise ? "stress search" : "tuning convergence")) +
                     "\nset xlabel 'evaluation'\nset ylabel '" + (maximise ? "value" : "objective") +
                     "'\nset key outside right\nset logscale y\nplot " + src +
                     " u 1:($2 > 0 ? $2 : 1/0):4 w p pt 7 ps 0.4 lc variable notitle, " + src +
                     " u 1:($3 > 0 ? $3 : 1/0) w steps lw 2 lc rgb '#000000' t 'best so far'" + keys.str() + "\n"
                     "unset logscale y\nset title 'decision variables of the best point so far, each scaled to its search range'\n"
                     "set ylabel 'position in range'\nset yrange [-0.05:1.05]\nset key outside right\n";
  if (!names.empty()) plot += "plot " + vars.str() + "\n";
  plot += "unset multiplot\n";
  RenderFigures(dir, {{png.filename().string(), plot, "1000,950"}});
}

}  // namespace asmc::app
