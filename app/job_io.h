#pragma once
/// What the long jobs (tune, stress) share in the front end: the
/// checkpoint file, progress on stderr, signal handling, and the trace of
/// evaluations with its plot.

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cluster/cluster.h"
#include "app/errors.h"
#include "app/meter.h"
#include "core/stop.h"
#include "tuning/search.h"

namespace asmc::app {

/// A long job's recorded evaluations, one list per search it runs (a
/// tuning job, each adversarial round, each front point).
struct Checkpoint {
  std::string kind;  ///< "tune" or "stress"
  std::string scenario_name, scenario_fp, job_fp;
  std::vector<std::vector<tuning::EvalRecord>> jobs;
  double elapsed = 0.0;
};

/// Seconds between checkpoints unless --checkpoint-every says otherwise.
inline constexpr double kCheckpointEverySeconds = 5.0;

void WriteCheckpoint(const std::string& path, const Checkpoint& checkpoint);
/// Reads a checkpoint and checks it belongs to this job (kind and
/// fingerprints); throws InputError naming the file and what differs.
Checkpoint ReadCheckpoint(const std::string& path, const Checkpoint& expected);

/// A search job's progress (app/meter.h): on a terminal the evaluations
/// done, their rate, the time left and the best value, with a line each
/// time the best value shown changes; nothing when quiet or when stderr is
/// not a terminal. `maximise`: the search minimises the negated value
/// (stress), the value shown is the one maximised.
class Progress {
 public:
  Progress(const Hooks& hooks, std::string label, int budget, bool maximise = false);
  /// One evaluation of search job `job` (jobs run one after another).
  void Update(const tuning::EvalRecord& r, const tuning::SearchResult& so_far, int job = 0);
  void Line(const std::string& text);
  void Finish();

 private:
  Meter meter_;
  bool maximise_;
  int fresh_ = 0, job_ = 0, before_ = 0, last_ = 0;
  std::string shown_best_;
};

/// Runs a search job (`search()`, a tune or a stress) and finishes its
/// progress display whatever happens. On a resume, a std::runtime_error of
/// the search (a replay that does not match) is the checkpoint's fault and
/// becomes an input error naming it; a rank failure or a stop keeps its own
/// kind and exit status.
template <typename F>
auto RunSearch(Progress& progress, bool resume, const std::string& checkpoint, F&& search) {
  try {
    auto result = search();
    progress.Finish();
    return result;
  } catch (const cluster::RankFailure&) {
    progress.Finish();
    throw;
  } catch (const Stopped&) {
    progress.Finish();
    throw;
  } catch (const std::runtime_error& e) {
    progress.Finish();
    if (resume) throw MakeInputError(checkpoint, e.what());
    throw;
  }
}

/// The path beside `out` with a new suffix: "g.json" + ".trace.csv" -> "g.trace.csv".
std::string Beside(const std::string& out, const std::string& suffix);

}  // namespace asmc::app
