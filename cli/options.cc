#include "cli/options.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>

#include "app/file_io.h"
#include "cli/report.h"
#include "core/format.h"

namespace asmc::app {
namespace {

nlohmann::json& Given() {
  static nlohmann::json given = nlohmann::json::array();
  return given;
}


std::string KeyHelp(const OptionRow& row, const Key& key, const nlohmann::json& defaults) {
  const nlohmann::json value = JsonAt(defaults, key.key);
  std::string help = row.help + " (" + (key.value ? "sets " : "") + "config key " + key.key;
  if (key.value) help += ": " + std::string(key.value);
  if (!value.is_null())
    help += "; default " + (value.is_string()   ? value.get<std::string>()
                            : value.is_number() ? FormatNumber(value.get<double>())
                                                : value.dump());
  return help + ")";
}

/// CLI11's option of a value row, whatever its type (a free function:
/// clang 14 mis-compiles `if constexpr` in a generic lambda of a lambda).
template <typename T>
CLI::Option* AddValue(CLI::App* cmd, const OptionRow& row, T* target) {
  CLI::Option* option = cmd->add_option(row.flag, *target, row.help);
  if constexpr (!std::is_same_v<T, std::vector<std::string>> && !std::is_same_v<T, std::optional<double>> &&
                !std::is_same_v<T, std::optional<std::string>> &&
                !std::is_same_v<T, std::optional<long long>>)
    option->capture_default_str();
  return option;
}
CLI::Option* AddValue(CLI::App* cmd, const OptionRow& row, bool* target) {
  return cmd->add_flag(row.flag, *target, row.help);
}
CLI::Option* AddValue(CLI::App*, const OptionRow&, const Key&) { return nullptr; }

struct AddTarget {
  CLI::App* cmd;
  const OptionRow& row;
  template <typename A>
  CLI::Option* operator()(const A& alt) const {
    return AddValue(cmd, row, alt);
  }
};

}  // namespace

void AddOptionTable(CLI::App* cmd, const std::vector<OptionRow>& rows, const KeyTable& keys) {
  for (const OptionRow& row : rows) {
    CLI::Option* option = nullptr;
    if (const Key* key = std::get_if<Key>(&row.target)) {
      if (!keys.flags) throw InternalError(std::string(row.flag) + ": a Key row needs the table's KeyFlags");
      if (!keys.keys.empty() && std::find(keys.keys.begin(), keys.keys.end(), key->key) == keys.keys.end())
        throw InternalError(std::string(row.flag) + " stands for the config key '" + key->key +
                            "', which its config does not have");
      KeyFlags* flags = keys.flags;
      const std::string help = KeyHelp(row, *key, keys.defaults), name = key->key;
      const std::string flag = CLI::detail::split(row.flag, ',').front();
      auto add = [flags, name, flag](const std::string& value) {
        for (const KeyFlags::Given& g : flags->given)
          if (g.key == name && g.flag != flag)
            throw CLI::ValidationError(flag, "contradicts " + g.flag + " (both set " + name + ")");
        flags->given.push_back({name, flag, value});
      };
      if (key->value) {
        const std::string value = key->value;
        option = cmd->add_flag_callback(
            row.flag, [add, value] { add(value); }, help);
      } else {
        option = cmd->add_option_function<std::string>(row.flag, add, help);
      }
    } else {
      option = std::visit(AddTarget{cmd, row}, row.target);
    }
    if (row.required) option->required();
    if (row.check.kind != Check::Kind::kAny) {
      const Check check = row.check;
      option->check(CLI::Validator([check](std::string& text) { return check(text); }, check.TypeName()));
    }
  }
}

nlohmann::json GivenOptions() { return Given(); }

void WriteJobReport(const std::string& path, const std::string& command, ReportInputs page) {
  if (path.empty()) return;
  page.command = command;
  page.options = GivenOptions();
  WriteTextAtomically(path, ReportHtml(page));
}

void RecordGivenOptions(const CLI::App& cmd) {
  nlohmann::json& given = Given();
  given = nlohmann::json::array();
  for (const CLI::Option* option : cmd.get_options()) {
    if (option->count() == 0 || option->get_name() == "--help") continue;
    std::string value;
    for (const std::string& r : option->results()) value += (value.empty() ? "" : " ") + r;
    if (option->get_expected_min() == 0) value = "on";
    given.push_back({option->get_name(), value});
  }
}

}  // namespace asmc::app
