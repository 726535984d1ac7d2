#pragma once
/// Modules of asmc: parts with heavy dependencies (Ceres for identify, MPI
/// for cluster runs) that asmc loads only for the command that needs them,
/// so that every other command starts without loading those libraries.

#include <stdexcept>
#include <string>

namespace asmc::app {

/// A part of asmc that is not where it should be (a module missing or of
/// another build): the installation's fault, neither the input's nor a
/// defect of the code. One line, and its own status.
class InstallError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
inline constexpr int kExitUnavailable = 69;  ///< EX_UNAVAILABLE

/// Loads the module `file` from beside the asmc binary, or from
/// ../lib/asmc/ after `cmake --install`. Null on failure, with why in
/// `error` (each place tried). `global`: its symbols serve later modules.
void* LoadModule(const char* file, bool global, std::string* error);

}  // namespace asmc::app
