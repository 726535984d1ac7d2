// asmc report: one self-contained HTML page from the documents the jobs
// wrote (cli/report.h).

#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "app/errors.h"
#include "app/file_io.h"
#include "cli/report.h"

namespace asmc::app {

namespace {

/// The document at `path` (flag `flag`), which must have `key`: what tells
/// its kind.
nlohmann::json ReadDocument(const std::string& flag, const std::string& path, const char* key, const char* kind) {
  if (path.empty()) return nullptr;
  nlohmann::json j = ParseJsonText(ReadTextFile(path, flag), path);
  if (!j.is_object() || !j.contains(key))
    throw InputError(path + ": " + flag + " expects " + kind + " (a JSON object with '" + key + "')");
  return j;
}

}  // namespace

int RunReport(const ReportArgs& args) {
  if (args.out.empty()) throw InputError("--out: a path for the HTML page is required");
  if (args.gains.empty() && args.validation.empty() && args.stress.empty() && args.params.empty())
    throw InputError("report: give at least one of --gains, --validation, --stress, --params");
  namespace fs = std::filesystem;
  const fs::path g(args.gains);
  const std::string trace = args.gains.empty() ? "" : ((g.parent_path() / g.stem()).string() + ".trace.csv");
  CheckOutputs({{"--out", args.out}}, {{"--gains", args.gains},
                                       {"--validation", args.validation},
                                       {"--stress", args.stress},
                                       {"--params", args.params},
                                       {"--gains", trace}});
  ReportInputs page;
  page.gains = ReadDocument("--gains", args.gains, "controller_type", "a gain file");
  page.gains_path = args.gains;
  if (!trace.empty() && fs::exists(trace)) page.trace = ReadTraceRows(trace);
  page.validation = ReadDocument("--validation", args.validation, "gains", "a validate --out document");
  if (page.validation.is_object() && !page.validation["gains"].is_object())
    throw InputError(args.validation + ": --validation expects a validate --out document ('gains' is a section)");
  page.stress = ReadDocument("--stress", args.stress, "worst", "a stress --out document");
  page.params = ReadDocument("--params", args.params, "parameters", "an identify --out document");
  OutputTransaction outputs;  // the page, or nothing (not the folder made for it either)
  WriteTextAtomically(args.out, ReportHtml(page));
  outputs.Commit();
  if (!args.quiet) std::cout << "wrote " << args.out << "\n";
  return kExitOk;
}

}  // namespace asmc::app
