#pragma once
/// The command line's hooks for a job (app/hooks.h): on a terminal, the
/// job's progress as one line on stderr redrawn at most ten times a second
/// with the work done, the rate and the time left (docs/files.md,
/// "Progress"); the job's lines on stderr; nothing of either under -q, and
/// no progress line when stderr is not a terminal. Under mpirun, the MPI
/// runtime's dealer runs the job's ensembles.

#include <atomic>

#include "app/hooks.h"

namespace asmc::app {

Hooks TerminalHooks(bool quiet, const std::atomic<bool>* stop = nullptr);

}  // namespace asmc::app
