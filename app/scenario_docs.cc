#include "app/scenario_docs.h"

#include "core/metrics.h"

#include <algorithm>
#include <cctype>
#include <regex>
#include <sstream>

#include "app/scenario_io.h"
#include "core/format.h"

namespace asmc::app {

const std::vector<KeyDoc>& ScenarioKeyDocs() { return ScenarioSchema().Docs(); }

namespace {

/// paper-infinity's document, as the schema reads its values back.
const nlohmann::json& Defaults() {
  static const nlohmann::json doc = [] {
    ScenarioRequest request;
    request.scenario = "paper-infinity";
    return ScenarioDocument(LoadScenario(request).scenario);
  }();
  return doc;
}


std::string Shown(const nlohmann::json& v) {
  if (v.is_null()) return "none";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number()) return FormatNumber(v.get<double>(), 6);
  if (v.is_string()) return "`" + v.get<std::string>() + "`";
  if (v.is_array()) {
    std::string out;
    for (const auto& e : v) out += (out.empty() ? "" : ", ") + Shown(e);
    return "[" + out + "]";
  }
  return v.dump();
}

}  // namespace

std::string ScenarioKeysList() {
  std::ostringstream os;
  for (const std::string& key : ScenarioSchema().Keys()) os << key << " " << Shown(JsonAt(Defaults(), key)) << "\n";
  return os.str();
}

std::size_t RowDocuments(const KeyDoc& row, const std::string& key) {
  std::size_t best = 0;
  for (const std::string& k : row.keys) {
    if (k == key) return 1000000;  // named whole
    // A pattern: each word in capitals matches one name of letters, digits and '_'.
    std::string re;
    std::size_t fixed = 0;
    for (std::size_t i = 0; i < k.size();) {
      if (std::isupper(static_cast<unsigned char>(k[i]))) {
        while (i < k.size() && (std::isupper(static_cast<unsigned char>(k[i])) || k[i] == '_')) ++i;
        re += "[A-Za-z0-9_]+";
      } else {
        re += k[i] == '.' ? std::string("\\.") : std::string(1, k[i]);
        ++fixed;
        ++i;
      }
    }
    if (re != k && std::regex_match(key, std::regex(re))) best = std::max(best, fixed);
  }
  return best;
}

const KeyDoc* DocumentingRow(const std::vector<KeyDoc>& rows, const std::string& key, bool* ambiguous) {
  const KeyDoc* best = nullptr;
  std::size_t score = 0;
  bool tie = false;
  for (const KeyDoc& row : rows) {
    const std::size_t s = RowDocuments(row, key);
    if (s == 0) continue;
    if (s > score) best = &row, score = s, tie = false;
    else if (s == score) tie = true;
  }
  if (ambiguous) *ambiguous = tie;
  return tie ? nullptr : best;
}

std::string KeysMarkdown(const std::vector<KeyDoc>& rows, const nlohmann::json& defaults) {
  std::ostringstream os;
  os << "| key | meaning | default |\n|---|---|---|\n";
  for (const KeyDoc& row : rows) {
    std::string keys, values;
    const std::string first = row.keys.front();
    const std::size_t dot = first.rfind('.');
    const std::string section = dot == std::string::npos ? "" : first.substr(0, dot + 1);
    for (const std::string& k : row.keys) {
      const bool short_name = &k != &row.keys.front() && !section.empty() && k.rfind(section, 0) == 0;
      keys += (keys.empty() ? "`" : ", `") + (short_name ? k.substr(section.size() - 1) : k) + "`";
      values += (values.empty() ? "" : ", ") + Shown(JsonAt(defaults, k));
    }
    os << "| " << keys << " | " << row.meaning << " | " << (row.default_text.empty() ? values : row.default_text)
       << " |\n";
  }
  return os.str();
}

std::string ScenarioKeysMarkdown() { return KeysMarkdown(ScenarioKeyDocs(), Defaults()); }

std::string MetricsMarkdown() {
  std::string out =
      "| name | definition | unit | default weight |\n"
      "|---|---|---|---|\n";
  for (const MetricRow& r : kMetricRows) {
    const std::string definition = *r.definition ? r.definition : r.meaning;
    std::string weight = "-";
    if (r.scored) {
      std::ostringstream w;
      w << r.default_weight;
      weight = w.str();
    }
    out += std::string("| `") + r.name + "`" + (r.kind == MetricRow::Kind::kPair ? " (per wheel)" : "") + " | " +
           definition + " | " + r.unit + " | " + weight + " |\n";
  }
  return out;
}

}  // namespace asmc::app
