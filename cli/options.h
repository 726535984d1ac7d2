#pragma once
/// The option table of a subcommand: each option declared once, as a row
/// (flag, help, where its value goes, what it must be and, for a flag that
/// stands for a key of the job's config file, that key). CLI11's option, the
/// help text with its default, the one-line refusal, the config key the flag
/// sets and the report's echo of what was given follow from the row
/// (docs/architecture.md, "Adding a subcommand").

#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "app/fields.h"

namespace CLI {
class App;
}

namespace asmc::app {

void AddOptionTable(CLI::App* cmd, const std::vector<OptionRow>& rows, const KeyTable& keys = {});

/// The options given to the subcommand that runs, as [[flag, value], ...]
/// in the order CLI11 lists them: the echo of a job's report.
nlohmann::json GivenOptions();
void RecordGivenOptions(const CLI::App& cmd);

struct ReportInputs;  // cli/report.h
/// A job's --report page: `page` with the command and the options given
/// (GivenOptions) echoed at its top, written atomically to `path`; nothing
/// when `path` is empty.
void WriteJobReport(const std::string& path, const std::string& command, ReportInputs page);

}  // namespace asmc::app
