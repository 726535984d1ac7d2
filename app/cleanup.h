#pragma once
/// Temporary files of this process, removed when SIGINT or SIGTERM ends it.
///
/// Every temporary the front end writes (an output before its rename, plot
/// data, a figure before its rename) is registered while it exists. The
/// handler InstallCleanupOnSignal sets removes the registered files and then
/// ends the process by the same signal, with its usual exit status (130 for
/// SIGINT, 143 for SIGTERM). Long jobs (tune, stress) put their own handler
/// in place while they run, stop cleanly, and put this one back.

#include <string>

namespace asmc::app {

void InstallCleanupOnSignal();

/// What the handler prints after "asmc: stopped by SIGTERM " before it ends
/// the process (empty: nothing), such as what an MPI job was doing when its
/// launcher stopped it. Set it
/// from one thread; it is copied, so the handler never reads a half-written
/// line.
void SetSignalNote(const std::string& line);

/// While alive, the handler InstallCleanupOnSignal sets holds a signal
/// back: it is taken when this ends. An output transaction's commit renames
/// under it, so a signal leaves every output or none, never some.
class DeferCleanupSignal {
 public:
  DeferCleanupSignal();
  ~DeferCleanupSignal();
  DeferCleanupSignal(const DeferCleanupSignal&) = delete;
  DeferCleanupSignal& operator=(const DeferCleanupSignal&) = delete;
};

/// Registers a child process while alive: the handler kills it (SIGKILL)
/// and reaps it before it removes the temporaries, so that a child writing
/// into an output folder (gnuplot drawing a figure) cannot write after the
/// cleanup. It does not wait for the child itself.
class ChildProcess {
 public:
  explicit ChildProcess(int pid);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

 private:
  int slot_ = -1;
};

/// Registers `path` for removal on a signal while alive (it does not
/// create or remove the file itself).
class TemporaryPath {
 public:
  explicit TemporaryPath(const std::string& path);
  ~TemporaryPath();
  TemporaryPath(const TemporaryPath&) = delete;
  TemporaryPath& operator=(const TemporaryPath&) = delete;

 private:
  int slot_ = -1;
};

/// Registers a folder this process made for removal on a signal while
/// alive: after the files, the folders registered are removed, the last
/// registered first, each only where it is empty (rmdir).
class TemporaryFolder {
 public:
  explicit TemporaryFolder(const std::string& path);
  ~TemporaryFolder();
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;

 private:
  int slot_ = -1;
};

}  // namespace asmc::app
