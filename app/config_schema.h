#pragma once
/// A table of dotted keys ("plant.m_c") that a YAML document or a
/// `--set key=value` override may set on a target struct. Unknown keys are
/// errors that name the nearest valid key; every error names its source.

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <limits>
#include <type_traits>
#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/errors.h"
#include "core/named.h"
#include "core/problem.h"

namespace asmc::app {

/// Thrown by value converters: what the value must be ("must be a number").
class ValueError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where each key got its value: file path or "--set".
using Provenance = std::map<std::string, std::string>;

/// Parses YAML text from `source` (a path): a syntax error, invalid UTF-8
/// or a key given twice in one map is an InputError naming the line.
YAML::Node ParseYaml(const std::string& text, const std::string& source);

/// Refuses a document that, its aliases expanded, holds more values or
/// nests deeper than any file of asmc (an alias bomb), within a bounded
/// walk. ParseYaml calls it; so does a --set value.
void CheckYamlSize(const YAML::Node& root, const std::string& source);

/// The value at a dotted key ("search.budget") of a nested document, or null.
nlohmann::json JsonAt(const nlohmann::json& doc, const std::string& key);

/// Levenshtein distance, for "did you mean".
std::size_t EditDistance(const std::string& a, const std::string& b);
/// The candidate closest to `key`.
std::string NearestKey(const std::string& key, const std::vector<std::string>& candidates);

// Converters shared by every schema. Each throws ValueError.
double ToFiniteNumber(const YAML::Node& node);
std::array<double, 2> ToPair(const YAML::Node& node);  ///< scalar (both) or [a, b]
long ToInteger(const YAML::Node& node);
bool ToBool(const YAML::Node& node);
std::string ToText(const YAML::Node& node);
/// "what (got 'x')" for the scalar in node, for error messages.
std::string Got(const YAML::Node& node);
/// What a range allows, in words: "in [0, 1]", "in (0, 10]", ">= 1".
std::string RangeText(double lo, double hi, bool lo_open = false);
/// A finite number in [lo, hi] (lo excluded when lo_open), a whole number
/// in [lo, hi], a seed in [0, 2^64 - 1]: ValueError naming the range else.
/// The option tables check flags with the same words (cli/options.h).
double ToNumberIn(const YAML::Node& node, double lo, double hi, bool lo_open = false);
long ToWholeIn(const YAML::Node& node, long lo, long hi);
std::uint64_t ToSeed(const YAML::Node& node);
/// What every seed must be, for messages.
inline constexpr const char* kSeedRange = "must be a whole number in [0, 18446744073709551615]";

/// The value named `text`; ValueError "must be one of a, b (got 'x')" else.
template <typename E, std::size_t N>
E PickNamed(const std::array<Named<E>, N>& table, const std::string& text) {
  for (const auto& c : table)
    if (text == c.name) return c.value;
  throw ValueError("must be one of " + NameList(table) + " (got '" + text + "')");
}

/// One row of a config's key table in the docs: its keys (full dotted
/// names), their meaning with units, and a default to show instead of the
/// values ("" for the values the schema reads back). A key may be a
/// pattern: a word in capitals (METRIC, PARAM, NAME, COLUMN) stands for any
/// name, and the row's default is then its `default_text`.
struct KeyDoc {
  std::vector<std::string> keys;
  std::string meaning;
  std::string default_text;
};

/// Rows as JSON (`[{"keys", "meaning", "default"}]`) and back: how the
/// identify module hands its config's rows to the program.
nlohmann::json KeyDocsToJson(const std::vector<KeyDoc>& rows);
std::vector<KeyDoc> KeyDocsFromJson(const nlohmann::json& rows);

template <typename Target>
class ConfigSchema;

// Keys bound to one field of the target. Each `get` is a generic lambda
// returning a reference into the target, so one accessor serves the setter
// and the document's getter.

/// A finite number, in [lo, hi] (lo excluded when lo_open) when a bound is given.
template <typename T, typename Get>
void AddNumber(ConfigSchema<T>& s, const std::string& key, Get get,
               double lo = -std::numeric_limits<double>::infinity(),
               double hi = std::numeric_limits<double>::infinity(), bool lo_open = false) {
  const bool bounded = std::isfinite(lo) || std::isfinite(hi);
  s.Add(
      key, [=](T& t, const YAML::Node& n) { get(t) = bounded ? ToNumberIn(n, lo, hi, lo_open) : ToFiniteNumber(n); },
      [get](const T& t) { return nlohmann::json(get(t)); });
}
/// A whole number in [lo, hi].
template <typename T, typename Get>
void AddCount(ConfigSchema<T>& s, const std::string& key, long lo, long hi, Get get) {
  s.Add(
      key,
      [get, lo, hi](T& t, const YAML::Node& n) {
        get(t) = static_cast<std::remove_reference_t<decltype(get(t))>>(ToWholeIn(n, lo, hi));
      },
      [get](const T& t) { return nlohmann::json(get(t)); });
}
template <typename T, typename Get>
void AddPair(ConfigSchema<T>& s, const std::string& key, Get get) {
  s.Add(
      key, [get](T& t, const YAML::Node& n) { get(t) = ToPair(n); }, [get](const T& t) { return nlohmann::json(get(t)); });
}
template <typename T, typename Get>
void AddBool(ConfigSchema<T>& s, const std::string& key, Get get) {
  s.Add(
      key, [get](T& t, const YAML::Node& n) { get(t) = ToBool(n); }, [get](const T& t) { return nlohmann::json(get(t)); });
}
template <typename T, typename Get>
void AddText(ConfigSchema<T>& s, const std::string& key, Get get) {
  s.Add(
      key, [get](T& t, const YAML::Node& n) { get(t) = ToText(n); }, [get](const T& t) { return nlohmann::json(get(t)); });
}
/// A seed: a whole number in [0, 2^64 - 1].
template <typename T, typename Get>
void AddSeed(ConfigSchema<T>& s, const std::string& key, Get get) {
  s.Add(
      key, [get](T& t, const YAML::Node& n) { get(t) = ToSeed(n); }, [get](const T& t) { return nlohmann::json(get(t)); });
}
/// A choice among the named values of an enum's table (core/named.h).
template <typename T, typename E, std::size_t N, typename Get>
void AddChoice(ConfigSchema<T>& s, const std::string& key, const std::array<Named<E>, N>& table, Get get) {
  s.Add(
      key, [get, &table](T& t, const YAML::Node& n) { get(t) = PickNamed(table, ToText(n)); },
      [get, &table](const T& t) { return nlohmann::json(NameOf(table, get(t))); });
}

template <typename Target>
class ConfigSchema {
 public:
  using Setter = std::function<void(Target&, const YAML::Node&)>;
  /// The key's value as JSON for a document; null leaves the key out.
  using Getter = std::function<nlohmann::json(const Target&)>;

  void Add(const std::string& key, Setter setter, Getter getter = {}) {
    fields_[key] = std::move(setter);
    if (getter) getters_[key] = std::move(getter);
    for (std::size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', dot + 1))
      sections_.insert(key.substr(0, dot));
  }

  /// Every key that has a getter, as a nested document (sections as maps)
  /// that ApplyDocument reads back to the same values. JSON is YAML, so the
  /// document can be stored in a JSON file and read with the YAML reader.
  nlohmann::json ToDocument(const Target& target) const {
    nlohmann::json doc = nlohmann::json::object();
    for (const auto& [key, get] : getters_) {
      nlohmann::json value = get(target);
      if (value.is_null()) continue;
      nlohmann::json* node = &doc;
      std::size_t start = 0;
      for (std::size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', start)) {
        node = &(*node)[key.substr(start, dot - start)];
        start = dot + 1;
      }
      (*node)[key.substr(start)] = std::move(value);
    }
    return doc;
  }

  /// The help of keys of the schema, given beside their Add: one row of
  /// the docs' key table (app/scenario_docs.h writes it), in the order the
  /// rows are given. A test fails for a key without its row.
  void Document(std::vector<std::string> keys, std::string meaning, std::string default_text = "") {
    docs_.push_back({std::move(keys), std::move(meaning), std::move(default_text)});
  }
  const std::vector<KeyDoc>& Docs() const { return docs_; }

  std::vector<std::string> Keys() const {
    std::vector<std::string> keys;
    for (const auto& [k, v] : fields_) keys.push_back(k);
    return keys;
  }

  bool Has(const std::string& key) const { return fields_.count(key) > 0; }

  /// Applies every key of a YAML map. `source` names the file in errors.
  /// `shown` prefixes the keys in error messages (a document nested in
  /// another file, such as the scenario section of a tuning config).
  void ApplyDocument(Target& target, const YAML::Node& root, const std::string& source,
                     Provenance& provenance, const std::string& shown = "") const {
    if (!root || root.IsNull()) return;
    if (!root.IsMap()) throw ValueErrorAt(source, shown, "the document must be a map of keys");
    ApplyMap(target, root, "", source, provenance, shown);
  }

  /// Applies "key=value"; the value is read as YAML ("2", "[1, 2]", "sat").
  void ApplyOverride(Target& target, const std::string& assignment, const std::string& source,
                     Provenance& provenance) const {
    const std::size_t eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) throw ValueErrorAt(source, assignment, "expected key=value");
    const std::string key = assignment.substr(0, eq);
    const std::string text = assignment.substr(eq + 1);
    if (sections_.count(key)) {
      std::string example;
      for (const std::string& k : Keys())
        if (k.rfind(key + ".", 0) == 0) {
          example = k;
          break;
        }
      throw MakeInputError(source, "'" + key + "' is a section, not a value; set one of its keys (" + example +
                                       "=...)");
    }
    if (!Has(key)) throw UnknownKey(source, key);
    YAML::Node value;
    try {
      value = YAML::Load(text);
    } catch (const YAML::Exception&) {
      // A value that opens a list or map and does not close it is not text.
      if (!text.empty() && (text.front() == '[' || text.front() == '{'))
        throw ValueErrorAt(source, key,
                           "not a complete YAML " + std::string(text.front() == '[' ? "list" : "map") + " (got '" +
                               text + "'); write it whole, e.g. " + key + "=[1, 2]");
      value = YAML::Node(text);
    }
    CheckYamlSize(value, source + " " + key);
    ApplyLeaf(target, key, value, source, provenance);
  }

  /// Applies one key's value, as a flag that stands for the key gives it
  /// (cli/options.h): errors read "FLAG: what is allowed".
  void ApplyValue(Target& target, const std::string& key, const YAML::Node& value, const std::string& flag,
                  Provenance& provenance) const {
    if (!Has(key)) throw InternalError(flag + " stands for the config key '" + key + "', which no schema has");
    try {
      fields_.at(key)(target, value);
    } catch (const ValueError& e) {
      throw MakeInputError(flag, e.what());
    }
    provenance[key] = flag;
  }

 private:
  static InputError ValueErrorAt(const std::string& source, const std::string& key, const std::string& what) {
    return MakeInputError(source, key.empty() ? what : key + ": " + what);
  }
  InputError UnknownKey(const std::string& source, const std::string& key,
                        const std::string& shown = "") const {
    std::vector<std::string> candidates = Keys();
    candidates.insert(candidates.end(), sections_.begin(), sections_.end());
    return MakeInputError(source, "unknown key '" + shown + key + "'; did you mean '" + shown +
                                      NearestKey(key, candidates) + "'?");
  }

  void ApplyMap(Target& target, const YAML::Node& map, const std::string& prefix, const std::string& source,
                Provenance& provenance, const std::string& shown) const {
    for (const auto& kv : map) {
      const std::string name = kv.first.Scalar();
      const std::string key = prefix.empty() ? name : prefix + "." + name;
      if (Has(key)) {
        ApplyLeaf(target, key, kv.second, source, provenance, shown);
      } else if (sections_.count(key)) {
        if (!kv.second.IsMap() && !kv.second.IsNull())
          throw ValueErrorAt(source, shown + key, "is a section: expected a map of keys under it");
        if (kv.second.IsMap()) ApplyMap(target, kv.second, key, source, provenance, shown);
      } else {
        throw UnknownKey(source, key, shown);
      }
    }
  }

  void ApplyLeaf(Target& target, const std::string& key, const YAML::Node& value, const std::string& source,
                 Provenance& provenance, const std::string& shown = "") const {
    try {
      fields_.at(key)(target, value);
    } catch (const ValueError& e) {
      throw ValueErrorAt(source, shown + key, e.what());
    } catch (const YAML::Exception& e) {
      throw ValueErrorAt(source, shown + key, std::string("cannot read the value (") + e.msg + ")");
    }
    provenance[key] = source;
  }

  std::map<std::string, Setter> fields_;
  std::map<std::string, Getter> getters_;
  std::set<std::string> sections_;
  std::vector<KeyDoc> docs_;
};

}  // namespace asmc::app
