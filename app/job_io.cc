#include "app/job_io.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <utility>

#include "app/errors.h"
#include "app/file_io.h"
#include "app/tune_config.h"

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

Progress::Progress(const Hooks& hooks, std::string label, int budget, bool maximise)
    : meter_(hooks, std::move(label), "evaluations", budget), maximise_(maximise) {}

void Progress::Update(const tuning::EvalRecord& r, const tuning::SearchResult& so_far, int job) {
  if (job != job_) before_ += last_, job_ = job;  // the next search job
  last_ = so_far.evaluations;
  if (so_far.evaluations > so_far.replayed) ++fresh_;
  if (!meter_.Wanted()) return;
  char best[32];
  std::snprintf(best, sizeof best, "%.5g", maximise_ ? -so_far.best.penalised : so_far.best.penalised);
  const int done = before_ + so_far.evaluations;
  const bool changed = so_far.best_index == so_far.evaluations - 1 && best != shown_best_;
  if (changed && meter_.BestLines()) {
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

}  // namespace asmc::app
