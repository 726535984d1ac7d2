#pragma once
/// A stop request for the evaluations in progress. A long job (tune,
/// stress) gives its RunContext (core/run_context.h) the flag that its
/// SIGINT/SIGTERM handler sets; the lock-step lanes look at it every 1024
/// steps and end early, and EvaluateEnsemble then throws Stopped. The
/// evaluation in flight is given up, so the job can write what it has at
/// once: within the second an MPI launcher leaves between SIGTERM and
/// SIGKILL.

#include <stdexcept>

namespace asmc {

/// Thrown by an evaluation that a stop request ended; its results are lost.
class Stopped : public std::runtime_error {
 public:
  Stopped() : std::runtime_error("the evaluation was stopped by a stop request") {}
};

}  // namespace asmc
