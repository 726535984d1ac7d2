#pragma once
/// What an evaluation runs under, given by the job that asks for it: where
/// its ensembles run, the stop request it watches and the instruction set
/// of its lock-step lanes. Each job passes its own context down (app/hooks.h
/// makes one from a front end's hooks); nothing of it is process-wide, so
/// two jobs in one process (two Python threads, a test beside a job) never
/// see each other's runner or stop.

#include <atomic>
#include <optional>
#include <vector>

#include "core/batch_simulator.h"
#include "core/stop.h"

namespace asmc {

struct Scenario;
struct EnsembleMember;
struct EnsemblePath;
struct RunContext;

/// Where EvaluateEnsemble sends its work, such as the ranks of an MPI job
/// (cluster/cluster.h). A runner must give each member the metrics
/// EvaluateEnsembleHere gives it, so that where members run never changes a
/// result; it watches the context's stop request.
using EnsembleRunner = std::vector<RunMetrics> (*)(const Scenario& scenario,
                                                   const std::vector<EnsembleMember>& members, int threads,
                                                   EnsemblePath* path, const RunContext& context);

struct RunContext {
  /// Null: this process evaluates, on threads.
  EnsembleRunner runner = nullptr;
  /// Once set, the lanes end within 1024 steps and the evaluation throws
  /// Stopped; its results are lost. Null: nothing stops it. The flag
  /// outlives every evaluation run under the context.
  const std::atomic<bool>* stop = nullptr;
  /// The lanes' instruction set; nullopt: the best this CPU has
  /// (docs/simd.md). Every one gives the same bits.
  std::optional<BatchIsa> isa;

  bool StopRequested() const { return stop != nullptr && stop->load(std::memory_order_relaxed); }
  void ThrowIfStopped() const {
    if (StopRequested()) throw Stopped();
  }
  /// The instruction set the lanes run: `isa`, else the best this CPU has.
  /// Throws std::invalid_argument when this CPU lacks the one asked for.
  BatchIsa Isa() const;
  /// The same context evaluating here (what a runner gives its own share).
  RunContext Here() const {
    RunContext c = *this;
    c.runner = nullptr;
    return c;
  }
};

}  // namespace asmc
