#pragma once
/// The options of a job (app/jobs.h) as rows: each declared once, with its
/// flag, help, where its value goes, what it must be and, for an option
/// that stands for a key of the job's config file, that key. The command
/// line's options (cli/options.h), the Python keywords (python/module.cc),
/// the refusal of a bad value (one line: the flag and what is allowed) and
/// each Options::Validate follow from the rows; so do the options that
/// several jobs share (--threads, --seed, --ensemble, --quiet), declared
/// here once with one range and one help.

#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "app/config_schema.h"
#include "core/problem.h"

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

/// One option of a job, declared once: its flag, help, where its value goes
/// and what it must be. The command line's flag (cli/options.h), the Python
/// keyword (`--checkpoint-every` is `checkpoint_every`), the refusal of a
/// bad value and Options::Validate all follow from the row.
struct OptionRow {
  const char* flag;  ///< "--name" or "--name,-n"; a name without dashes is positional
  std::string help;
  Target target;
  Check check = {};
  bool required = false;
  /// The name without dashes or the short form: "checkpoint-every".
  std::string Name() const;
  /// The Python keyword: "checkpoint_every".
  std::string Keyword() const;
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

/// A value given by name, as a string (a flag's text, or a Python value
/// written as text), to the row of that name: checked by the row's Check,
/// then stored; a list row appends. Throws InputError "FLAG: what is
/// allowed" for a bad value, and for a name no row has, naming the nearest.
void SetOption(const std::vector<OptionRow>& rows, const std::string& name, std::string text,
               const KeyTable& keys = {});
/// A switch (a row whose target is a bool, or a Key with a value) given by
/// name; InputError when the row takes a value.
void SetSwitch(const std::vector<OptionRow>& rows, const std::string& name, const KeyTable& keys = {});
/// The row of a name ("budget", "--budget" or "budget" as a keyword), or null.
const OptionRow* FindOption(const std::vector<OptionRow>& rows, const std::string& name);
/// Whether the row takes no value (a switch).
bool IsSwitch(const OptionRow& row);

/// The values the rows hold, checked again by their Checks (what a program
/// that fills an Options struct by hand gets from Validate), and each
/// required row given: the first problem, "FLAG: what is allowed".
Problem ValidateRows(const std::vector<OptionRow>& rows);

/// The value a row holds now, as its help shows a default ("" for none).
std::string ValueText(const OptionRow& row);

// The options several jobs share, each declared once: one flag, one range,
// one help. `what` ends the help where the jobs differ in what is counted.
OptionRow ThreadsRow(Target target);
OptionRow SeedRow(Target target, const std::string& what, bool required = false);
OptionRow EnsembleRow(Target target, const std::string& what);
OptionRow QuietRow(bool* target);

/// The upper bound of every count of members and of threads.
inline constexpr double kMaxMembers = 10000000;
inline constexpr double kMaxThreads = 4096;

}  // namespace asmc::app
