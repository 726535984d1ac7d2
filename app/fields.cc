#include "app/fields.h"

#include <algorithm>
#include <cmath>

#include "app/errors.h"
#include "core/format.h"

namespace asmc::app {
namespace {

std::string FlagOf(const OptionRow& row) {
  const std::string flag = row.flag;
  return flag.substr(0, flag.find(','));
}

struct Store {
  const OptionRow& row;
  const std::string& text;
  void operator()(std::string* t) const { *t = text; }
  void operator()(double* t) const { *t = std::stod(text); }
  void operator()(long long* t) const { *t = std::stoll(text); }
  void operator()(bool* t) const { *t = text == "true" || text == "1" || text == "on"; }
  void operator()(std::optional<double>* t) const { *t = std::stod(text); }
  void operator()(std::optional<std::string>* t) const { *t = text; }
  void operator()(std::optional<long long>* t) const { *t = std::stoll(text); }
  void operator()(std::vector<std::string>* t) const { t->push_back(text); }
  void operator()(const Key&) const {}
};

std::string Number(double v) { return FormatNumber(v); }

struct ShowValue {
  std::string operator()(const std::string* t) const { return *t; }
  std::string operator()(const double* t) const { return Number(*t); }
  std::string operator()(const long long* t) const { return std::to_string(*t); }
  std::string operator()(const bool* t) const { return *t ? "true" : "false"; }
  std::string operator()(const std::optional<double>* t) const { return *t ? Number(**t) : ""; }
  std::string operator()(const std::optional<std::string>* t) const { return *t ? **t : ""; }
  std::string operator()(const std::optional<long long>* t) const { return *t ? std::to_string(**t) : ""; }
  std::string operator()(const std::vector<std::string>* t) const {
    std::string out;
    for (const std::string& v : *t) out += (out.empty() ? "" : ",") + v;
    return out;
  }
  std::string operator()(const Key&) const { return ""; }
};

void GiveKey(const OptionRow& row, const Key& key, const std::string& value, const KeyTable& keys) {
  if (!keys.flags) throw InternalError(std::string(row.flag) + ": a Key row needs the table's KeyFlags");
  const std::string flag = FlagOf(row);
  for (const KeyFlags::Given& g : keys.flags->given)
    if (g.key == key.key && g.flag != flag)
      throw MakeInputError(flag, "contradicts " + g.flag + " (both set " + key.key + ")");
  keys.flags->given.push_back({key.key, flag, value});
}

}  // namespace


std::string Check::operator()(std::string& text) const {
  const YAML::Node node(text);
  try {
    switch (kind) {
      case Kind::kAny:
        return {};
      case Kind::kPath:
        return text.empty() ? "must not be empty (a path)" : "";
      case Kind::kNumber:
        ToNumberIn(node, lo, hi, lo_open);
        return {};
      case Kind::kWhole:
        text = std::to_string(ToWholeIn(node, static_cast<long>(lo), static_cast<long>(hi)));
        return {};
      case Kind::kSeed:
        text = std::to_string(ToSeed(node));
        return {};
      case Kind::kChoice:
        if (std::find(choices.begin(), choices.end(), text) != choices.end()) return {};
        {
          std::string list;
          for (const std::string& c : choices) list += (list.empty() ? "" : ", ") + c;
          return "must be one of " + list + " " + Got(node);
        }
    }
  } catch (const ValueError& e) {
    return e.what();
  }
  return {};
}

std::string Check::TypeName() const {
  switch (kind) {
    case Kind::kPath:
      return "PATH";
    case Kind::kNumber:
      return "NUMBER";
    case Kind::kWhole:
      return "INT";
    case Kind::kSeed:
      return "SEED";
    case Kind::kChoice:
      return "NAME";
    case Kind::kAny:
      break;
  }
  return "TEXT";
}

std::string OptionRow::Name() const {
  std::string flag = FlagOf(*this);
  while (!flag.empty() && flag.front() == '-') flag.erase(0, 1);
  return flag;
}

std::string OptionRow::Keyword() const {
  std::string name = Name();
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

bool IsSwitch(const OptionRow& row) {
  if (std::holds_alternative<bool*>(row.target)) return true;
  const Key* key = std::get_if<Key>(&row.target);
  return key != nullptr && key->value != nullptr;
}

const OptionRow* FindOption(const std::vector<OptionRow>& rows, const std::string& name) {
  std::string plain = name;
  while (!plain.empty() && plain.front() == '-') plain.erase(0, 1);
  for (const OptionRow& row : rows)
    if (row.Name() == plain || row.Keyword() == plain) return &row;
  return nullptr;
}

namespace {
const OptionRow& RowNamed(const std::vector<OptionRow>& rows, const std::string& name) {
  if (const OptionRow* row = FindOption(rows, name)) return *row;
  std::vector<std::string> names;
  for (const OptionRow& row : rows) names.push_back(row.Keyword());
  std::string plain = name;
  std::replace(plain.begin(), plain.end(), '-', '_');
  throw InputError(name + ": no such option; did you mean '" + NearestKey(plain, names) + "'?");
}
}  // namespace

void SetOption(const std::vector<OptionRow>& rows, const std::string& name, std::string text, const KeyTable& keys) {
  const OptionRow& row = RowNamed(rows, name);
  const std::string flag = FlagOf(row);
  if (IsSwitch(row)) throw MakeInputError(flag, "is a switch and takes no value (got '" + text + "')");
  if (row.check.kind != Check::Kind::kAny)
    if (std::string why = row.check(text); !why.empty()) throw MakeInputError(flag, why);
  if (const Key* key = std::get_if<Key>(&row.target)) return GiveKey(row, *key, text, keys);
  try {
    std::visit(Store{row, text}, row.target);
  } catch (const std::logic_error&) {  // std::stod and std::stoll
    throw MakeInputError(flag, "must be a number (got '" + text + "')");
  }
}

void SetSwitch(const std::vector<OptionRow>& rows, const std::string& name, const KeyTable& keys) {
  const OptionRow& row = RowNamed(rows, name);
  if (!IsSwitch(row)) throw MakeInputError(FlagOf(row), "takes a value, not a switch");
  if (const Key* key = std::get_if<Key>(&row.target)) return GiveKey(row, *key, key->value, keys);
  *std::get<bool*>(row.target) = true;
}

std::string ValueText(const OptionRow& row) {
  return std::visit(ShowValue{}, row.target);
}

Problem ValidateRows(const std::vector<OptionRow>& rows) {
  for (const OptionRow& row : rows) {
    if (std::holds_alternative<Key>(row.target) || std::holds_alternative<bool*>(row.target)) continue;
    const bool given = !ValueText(row).empty();
    if (row.required && !given) return Problem(FlagOf(row), "is required");
    if (!given || row.check.kind == Check::Kind::kAny) continue;
    if (const auto* list = std::get_if<std::vector<std::string>*>(&row.target)) {
      for (std::string text : **list)
        if (std::string why = row.check(text); !why.empty()) return Problem(FlagOf(row), why);
      continue;
    }
    std::string text = ValueText(row);
    if (std::string why = row.check(text); !why.empty()) return Problem(FlagOf(row), why);
  }
  return {};
}

OptionRow ThreadsRow(Target target) {
  return {"--threads", "threads (0: all cores)", target, Whole(0, kMaxThreads)};
}

OptionRow SeedRow(Target target, const std::string& what, bool required) {
  return {"--seed", "seed, a whole number: " + what, target, Seed(), required};
}

OptionRow EnsembleRow(Target target, const std::string& what) {
  return {"--ensemble", "ensemble members: " + what, target, Whole(1, kMaxMembers)};
}

OptionRow QuietRow(bool* target) {
  return {"--quiet,-q", "print nothing on success: no progress, notes or summary (errors still print)", target};
}

}  // namespace asmc::app
