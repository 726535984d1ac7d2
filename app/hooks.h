#pragma once
/// What a job (app/jobs.h) is given by the front end that runs it: where
/// its progress and its lines go, the stop request it watches and where its
/// ensembles run. The command line draws progress on a terminal and prints
/// the lines on stderr (cli/terminal.h); the Python module calls the user's
/// callback; a program of one's own may leave every field empty, and the
/// job then runs silently to its end, in this process.

#include <atomic>
#include <functional>
#include <string>

#include "core/run_context.h"

namespace asmc::app {

/// One report of a job's meter (app/meter.h).
struct ProgressEvent {
  std::string label;  ///< the job: "tune", "validate", ...
  std::string unit;   ///< what is counted: "evaluations", "member runs", ...
  long long done = 0;
  long long total = 0;   ///< 0 when unknown
  long long fresh = -1;  ///< done by this process (not replayed from a checkpoint), for a rate; -1: `done`
  std::string extra;     ///< what to show after the rate ("best 0.61")
  double elapsed = 0.0;  ///< seconds since the meter started
  bool force = false;    ///< show it now (a new best), whatever the last report's time
  bool finished = false;  ///< the meter is done: a drawn line is to be cleared
};

struct Hooks {
  /// Progress, at most twenty times a second, at every forced change and at
  /// the end. Null: nobody watches, and the jobs skip the bookkeeping.
  std::function<void(const ProgressEvent&)> progress;
  /// A line for the user, whole ("tune: law smc done ...", "asmc: note:
  /// ..."), as the command line prints it on stderr. Null: silent.
  std::function<void(const std::string&)> line;
  /// Whether tune and stress say each new best in a line of its own (above
  /// a drawn bar); the command line asks for them on a terminal only, where
  /// a log gets the meter's periodic whole line instead.
  bool best_lines = true;
  /// The stop request: once set, the evaluation in flight is given up and
  /// the job ends early (Stopped, or a partial result where the job keeps
  /// one, as tune and stress do). Null: nothing stops it.
  const std::atomic<bool>* stop = nullptr;
  /// Where ensembles run (core/run_context.h): null for this process; the
  /// command line gives the MPI runtime's dealer under mpirun.
  EnsembleRunner runner = nullptr;

  /// The context every evaluation of the job runs under.
  RunContext Context() const {
    RunContext c;
    c.runner = runner;
    c.stop = stop;
    return c;
  }
  void Line(const std::string& text) const {
    if (line) line(text);
  }
  /// "asmc: note: TEXT": what the run uses that the user may not expect.
  void Note(const std::string& text) const { Line("asmc: note: " + text); }
  bool StopRequested() const { return stop != nullptr && stop->load(std::memory_order_relaxed); }
};

}  // namespace asmc::app
