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

#include "app/config_schema.h"

namespace CLI {
class App;
}

namespace asmc::app {

/// What a flag's value must be. The words are the config schema's
/// (RangeText), so a flag and the key it stands for refuse alike.
struct Check {
  enum class Kind { kAny, kPath, kNumber, kWhole, kSeed, kChoice };
  Kind kind = Kind::kAny;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  std::vector<std::string> choices;  ///< kChoice: the names allowed
  /// Empty when `text` is allowed (a whole number is rewritten in digits:
  /// "1e3" becomes "1000"); else what is allowed and what was given.
  std::string operator()(std::string& text) const;
  std::string TypeName() const;  ///< PATH, NUMBER, INT, SEED: the help's word for the value
};
inline Check MakeCheck(Check::Kind kind, double lo = -std::numeric_limits<double>::infinity(),
                       double hi = std::numeric_limits<double>::infinity(), bool lo_open = false) {
  Check c;
  c.kind = kind, c.lo = lo, c.hi = hi, c.lo_open = lo_open;
  return c;
}
inline Check Path() { return MakeCheck(Check::Kind::kPath); }
inline Check Number(double lo, double hi, bool lo_open = false) {
  return MakeCheck(Check::Kind::kNumber, lo, hi, lo_open);
}
inline Check Whole(double lo, double hi) { return MakeCheck(Check::Kind::kWhole, lo, hi); }
inline Check Seed() { return MakeCheck(Check::Kind::kSeed); }
inline Check Choice(std::vector<std::string> names) {
  Check c = MakeCheck(Check::Kind::kChoice);
  c.choices = std::move(names);
  return c;
}

/// A flag that stands for a key of the job's config file: given, it sets
/// the key after the file, through the key's own check, and the config's
/// default is the flag's. A flag that takes no value sets `value`.
struct Key {
  const char* key;
  const char* value = nullptr;
};

/// The keys a command line's flags set, in the order given, each with the
/// flag that set it: the provenance of the key is that flag.
struct KeyFlags {
  struct Given {
    std::string key, flag, value;
  };
  std::vector<Given> given;

  template <typename T>
  void ApplyTo(const ConfigSchema<T>& schema, T& target, Provenance& provenance) const {
    for (const Given& g : given) schema.ApplyValue(target, g.key, YAML::Node(g.value), g.flag, provenance);
  }
};

using Target =
    std::variant<std::string*, double*, bool*, long long*, std::optional<double>*,
                 std::optional<std::string>*, std::optional<long long>*, std::vector<std::string>*, Key>;

struct OptionRow {
  const char* flag;  ///< "--name" or "--name,-n"; a name without dashes is positional
  std::string help;
  Target target;
  Check check = {};
  bool required = false;
};

/// Where a table's Key rows put what is given, and the document of the
/// config's defaults (ConfigSchema::ToDocument of the default config), from
/// which their help takes its default.
struct KeyTable {
  KeyFlags* flags = nullptr;
  nlohmann::json defaults;
  std::vector<std::string> keys;  ///< every key of the schema: a Key row naming another is a defect
};
template <typename T>
KeyTable KeysOf(KeyFlags& flags, const ConfigSchema<T>& schema, const T& defaults) {
  return {&flags, schema.ToDocument(defaults), schema.Keys()};
}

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
