/// asmc: the command-line front end (cli/command_line.h), on one process or
/// as rank 0 of an MPI job (cli/cluster.h).

#include "cli/cleanup.h"
#include "cli/cluster.h"
#include "cli/command_line.h"

int main(int argc, char** argv) {
  using namespace asmc::app;
  InstallCleanupOnSignal();
  if (const int status = cluster::Start(); status != 0) return status;
  if (cluster::Rank() > 0) return cluster::Serve();
  return cluster::Finish(RunCommandLine(argc, argv));
}
