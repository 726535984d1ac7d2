#pragma once
/// An asmc job across the ranks of MPI (docs/cluster.md). Under an MPI
/// launcher (mpirun, srun), rank 0 runs the command: it parses the flags,
/// runs NLopt or the adversary, writes every output and the checkpoint and
/// prints. Every other rank only evaluates: EvaluateEnsemble on rank 0
/// deals each evaluation's members out to all ranks, and each rank runs its
/// share in its lanes and threads, as one process would. A member's metrics
/// depend only on the member, and rank 0 puts them back in member order, so
/// every result is bit-identical to one process, for any number of ranks
/// and threads.
///
/// MPI itself lives in libasmc_mpi.so, loaded only under a launcher: a
/// plain run neither loads nor initialises it.

#include <stdexcept>
#include <string>

#include "core/run_context.h"

namespace asmc::cluster {

/// A rank that died, hung or failed: the job cannot go on. Its message
/// names the rank and what it was doing.
class RankFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Exit status of a job ended by a failed rank (EX_TEMPFAIL: resume it).
inline constexpr int kExitRankFailed = 75;

/// What the program around the cluster lends it (cli/main.cc gives asmc's).
struct Host {
  /// Loads a module of asmc by file name; null on failure, why in `error`.
  void* (*load_module)(const char* file, bool global, std::string* error) = nullptr;
  /// Says what the job is doing, for the line a signal's handler prints
  /// when the launcher stops it ("" clears it). May be null.
  void (*signal_note)(const std::string& line) = nullptr;
  /// The signal that stopped rank 0's job (0: none). May be null.
  int (*stop_signal)() = nullptr;
};

/// Joins the MPI job when a launcher started this process with more than
/// one rank; else does nothing. Returns 0, or an exit status after printing
/// one line (rank 0 only) when the job cannot start: an asmc built without
/// MPI, a missing module (EX_UNAVAILABLE), MPI_Init failing, a bad
/// ASMC_RANK_TIMEOUT.
int Start(const Host& host);

/// What a job ended by a failed rank leaves the user, in the words that end
/// its message: "the checkpoint keeps the evaluations it recorded before
/// (resume with --resume)" for a tune or stress with a checkpoint; "validate
/// keeps nothing; run it again" for validate. Set by each command.
void SetRecovery(const std::string& what_survives);

/// True while this process is one rank of several.
bool Active();
/// On rank 0 of several: the runner that deals an evaluation's members out
/// to the ranks (a job's RunContext takes it, app/hooks.h); null otherwise.
EnsembleRunner Runner();
int Rank();  ///< 0 without MPI
int Size();  ///< 1 without MPI

/// Ranks other than 0: evaluate what rank 0 sends until it says stop.
/// Returns the exit status.
int Serve();

/// Rank 0, at the end: tells the other ranks to stop and leaves MPI, or
/// after a RankFailure ends the whole job (MPI_Abort). Returns `status`.
int Finish(int status);

/// Threads for one rank when the user asks for 0 (all cores): the cores of
/// the node shared among the ranks on it.
int DefaultThreads();

}  // namespace asmc::cluster
