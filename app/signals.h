#pragma once
/// A front end's stop request from SIGINT and SIGTERM.

#include <atomic>

namespace asmc::app {

/// SIGINT and SIGTERM set a stop flag while alive, which a job gives its
/// evaluations (Hooks::stop, core/run_context.h), so that the one in flight
/// is given up and the job writes what it has at once (an MPI launcher
/// sends SIGKILL a second after SIGTERM); the previous handlers come back
/// on destruction. Signals are the process's: one at a time.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  const std::atomic<bool>* flag() const;
  int signal() const;  ///< the signal that stopped the job, 0 if none
  /// The exit status of a job stopped by the signal (128 + signal).
  int ExitStatus() const;
  const char* SignalName() const;
};

/// The signal that set the stop flag of the last StopOnSignal, 0 if none.
int LastStopSignal();

}  // namespace asmc::app
