// asmc export: the front end of the export job (app/export.h), which
// writes the controller, its replay program and the replay's rows.

#include <filesystem>
#include <iostream>

#include "app/errors.h"
#include "app/file_io.h"
#include "cli/commands.h"

namespace asmc::app {

int RunExport(const ExportArgs& args) {
  if (args.job.request.gains_file.empty()) throw InputError("--gains: the gain set to export is required");
  if (args.out_dir.empty()) throw InputError("--out: a folder for asmc_controller.h is required");
  CheckOutputs({{"--out", args.out_dir, true, {".h", ".c", ".csv"}}}, ScenarioInputs(args.job.request));
  const ExportSummary s = ExportJob(args.job);
  s.Write(args.out_dir);
  if (!args.quiet) std::cout << s.Text(args.out_dir);
  return kExitOk;
}

}  // namespace asmc::app
