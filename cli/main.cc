/// asmc: the command-line front end (cli/command_line.h), on one process or
/// as rank 0 of an MPI job (cluster/cluster.h).

#include "app/cleanup.h"
#include "cli/command_line.h"
#ifdef ASMC_WITH_TUNING
#include "app/signals.h"
#endif
#include "app/module.h"
#include "cluster/cluster.h"
#include "contact/engine.h"

int main(int argc, char** argv) {
  using namespace asmc::app;
  InstallCleanupOnSignal();
  asmc::contact::RegisterEngines();
  asmc::cluster::Host host;
  host.load_module = &LoadModule;
  host.signal_note = &SetSignalNote;
#ifdef ASMC_WITH_TUNING
  host.stop_signal = &LastStopSignal;
#endif
  if (const int status = asmc::cluster::Start(host); status != 0) return status;
  if (asmc::cluster::Rank() > 0) return asmc::cluster::Serve();
  return asmc::cluster::Finish(RunCommandLine(argc, argv));
}
