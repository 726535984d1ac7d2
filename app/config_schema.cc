#include "app/config_schema.h"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/format.h"

namespace asmc::app {

nlohmann::json JsonAt(const nlohmann::json& doc, const std::string& key) {
  const nlohmann::json* node = &doc;
  std::size_t start = 0;
  for (std::size_t dot = key.find('.');; dot = key.find('.', start)) {
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node->is_object() || !node->contains(part)) return nullptr;
    node = &(*node)[part];
    if (dot == std::string::npos) return *node;
    start = dot + 1;
  }
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

namespace {

/// The 1-based line of the first byte that is not valid UTF-8, or 0.
long InvalidUtf8Line(const std::string& text) {
  long line = 1;
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') ++line;
    std::size_t extra = 0;
    if (c >= 0x80) {
      if (c >= 0xc2 && c <= 0xdf)
        extra = 1;
      else if (c >= 0xe0 && c <= 0xef)
        extra = 2;
      else if (c >= 0xf0 && c <= 0xf4)
        extra = 3;
      else
        return line;
      if (i + extra >= n) return line;
      for (std::size_t k = 1; k <= extra; ++k)
        if ((static_cast<unsigned char>(text[i + k]) & 0xc0) != 0x80) return line;
    }
    i += extra + 1;
  }
  return 0;
}

/// The limits on a YAML document once its aliases are expanded: asmc's
/// files hold a few hundred values, nested a few levels deep.
constexpr long kMaxYamlValues = 100000;
constexpr int kMaxYamlDepth = 32;

/// Walks the document as its readers will, aliases expanded, and stops at
/// the limits: a few lines of aliases that name aliases (an "alias bomb")
/// expand to billions of values, which no reader should walk.
}  // namespace

void CheckYamlSize(const YAML::Node& root, const std::string& source) {
  long values = 0;
  std::vector<std::pair<YAML::Node, int>> stack = {{root, 0}};
  while (!stack.empty()) {
    const auto [node, depth] = stack.back();
    stack.pop_back();
    if (++values > kMaxYamlValues)
      throw InputError(source + ": more than " + std::to_string(kMaxYamlValues) +
                       " values once its YAML aliases (*name) are expanded; asmc's files hold a few hundred");
    if (depth > kMaxYamlDepth)
      throw InputError(source + ":" + std::to_string(node.Mark().line + 1) + ": nested more than " +
                       std::to_string(kMaxYamlDepth) + " levels deep; asmc's files nest a few levels");
    if (node.IsMap()) {
      for (const auto& item : node) {
        stack.emplace_back(item.first, depth + 1);
        stack.emplace_back(item.second, depth + 1);
      }
    } else if (node.IsSequence()) {
      for (const auto& item : node) stack.emplace_back(item, depth + 1);
    }
  }
}

namespace {

// Records where each document starts and where its first node is; the
// events inside are not kept.
struct DocumentStarts final : YAML::EventHandler {
  std::vector<YAML::Mark> starts, first_nodes;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { Node(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { Node(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string&) override { Node(mark); }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    Node(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    Node(mark);
  }
  void OnMapEnd() override {}

 private:
  void Node(const YAML::Mark& mark) {
    if (first_nodes.size() < starts.size()) first_nodes.push_back(mark);
  }
};

void CheckUniqueKeys(const YAML::Node& node, const std::string& source, const std::string& prefix) {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& item : node) {
      const std::string key = item.first.IsScalar() ? item.first.Scalar() : item.first.Tag();
      if (!seen.insert(key).second)
        throw InputError(source + ":" + std::to_string(item.first.Mark().line + 1) + ": key '" + prefix + key +
                         "' is given twice; give it once");
      CheckUniqueKeys(item.second, source, prefix + key + ".");
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) CheckUniqueKeys(item, source, prefix);
  }
}

}  // namespace

YAML::Node ParseYaml(const std::string& text, const std::string& source) {
  if (const long line = InvalidUtf8Line(text))
    throw InputError(source + ":" + std::to_string(line) + ": not valid UTF-8 text");
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos)
    throw InputError(source + ":" + std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n')) +
                     ": a NUL byte: a binary file, not YAML text");
  YAML::Node root;
  try {
    // yaml-cpp 0.7's LoadAll never ends on a ',' outside [ ] or { }: each
    // document it starts there is empty and leaves the ',' unread. The first
    // two documents' starts are found first; one at a ',' is refused.
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    DocumentStarts starts;
    for (int document = 0; document < 2 && parser.HandleNextDocument(starts); ++document) {
      const YAML::Mark& mark = starts.starts.back();
      if (mark.pos >= 0 && static_cast<std::size_t>(mark.pos) < text.size() && text[static_cast<std::size_t>(mark.pos)] == ',')
        throw InputError(source + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) +
                         ": YAML syntax error: a ',' outside [ ] or { }; in a block, give one item a line");
      if (document == 1)
        throw InputError(source + ":" +
                         std::to_string((starts.first_nodes.size() == 2 ? starts.first_nodes.back() : mark).line + 1) +
                         ": a second YAML document (after '---'); a file holds one document");
    }
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                     ": nested more than " + std::to_string(kMaxYamlDepth) +
                     " levels deep; asmc's files nest a few levels");
  } catch (const YAML::ParserException& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                     ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": cannot read YAML: " + e.msg);
  }
  if (!root || root.IsNull())
    throw InputError(source + ": empty (no keys, or only comments); give at least one key");
  CheckYamlSize(root, source);
  CheckUniqueKeys(root, source, "");
  return root;
}

nlohmann::json KeyDocsToJson(const std::vector<KeyDoc>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const KeyDoc& r : rows)
    out.push_back({{"keys", r.keys}, {"meaning", r.meaning}, {"default", r.default_text}});
  return out;
}

std::vector<KeyDoc> KeyDocsFromJson(const nlohmann::json& rows) {
  std::vector<KeyDoc> out;
  if (!rows.is_array()) return out;
  for (const auto& r : rows)
    out.push_back({r.value("keys", std::vector<std::string>{}), r.value("meaning", std::string()),
                   r.value("default", std::string())});
  return out;
}

std::string NearestKey(const std::string& key, const std::vector<std::string>& candidates) {
  // Prefer candidates in the same section, then the smallest edit distance.
  const std::string section = key.substr(0, key.rfind('.') == std::string::npos ? 0 : key.rfind('.'));
  std::string best;
  std::size_t best_score = static_cast<std::size_t>(-1);
  for (const auto& c : candidates) {
    std::size_t score = EditDistance(key, c) * 2;
    const std::string csec = c.substr(0, c.rfind('.') == std::string::npos ? 0 : c.rfind('.'));
    if (csec != section) score += 1;
    if (score < best_score) {
      best_score = score;
      best = c;
    }
  }
  return best;
}

std::string Got(const YAML::Node& node) {
  if (!node || node.IsNull()) return "(got nothing)";
  if (node.IsScalar()) return "(got '" + node.Scalar() + "')";
  if (node.IsSequence()) return "(got a list of " + std::to_string(node.size()) + ")";
  return "(got a map)";
}

double ToFiniteNumber(const YAML::Node& node) {
  if (!node.IsScalar()) throw ValueError("must be a number " + Got(node));
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw ValueError("must be a number " + Got(node));
  }
  if (!std::isfinite(v)) throw ValueError("must be a finite number " + Got(node));
  return v;
}

std::array<double, 2> ToPair(const YAML::Node& node) {
  if (node.IsScalar()) {
    const double v = ToFiniteNumber(node);
    return {v, v};
  }
  if (!node.IsSequence() || node.size() != 2)
    throw ValueError("must be a number (both channels) or a list of 2 numbers " + Got(node));
  std::array<double, 2> out{};
  for (std::size_t i = 0; i < 2; ++i) {
    try {
      out[i] = ToFiniteNumber(node[i]);
    } catch (const ValueError&) {
      throw ValueError("must be a list of 2 finite numbers (item " + std::to_string(i + 1) + " " + Got(node[i]) + ")");
    }
  }
  return out;
}

long ToInteger(const YAML::Node& node) {
  const double v = ToFiniteNumber(node);
  if (std::floor(v) != v || std::abs(v) > 9.0e15) throw ValueError("must be a whole number " + Got(node));
  return static_cast<long>(v);
}

bool ToBool(const YAML::Node& node) {
  if (!node.IsScalar()) throw ValueError("must be true or false " + Got(node));
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    throw ValueError("must be true or false " + Got(node));
  }
}

std::string RangeText(double lo, double hi, bool lo_open) {
  // Whole bounds in full digits: [1, 100000000], not [1, 1e+08].
  auto text = [](double v) {
    return std::floor(v) == v && std::abs(v) < 1e15 ? std::to_string(static_cast<long long>(v)) : FormatNumber(v);
  };
  if (!std::isfinite(hi)) return (lo_open ? "> " : ">= ") + text(lo);
  return std::string("in ") + (lo_open ? "(" : "[") + text(lo) + ", " + text(hi) + "]";
}

double ToNumberIn(const YAML::Node& node, double lo, double hi, bool lo_open) {
  const std::string allowed = "must be a number " + RangeText(lo, hi, lo_open) + " ";
  double v = 0.0;
  try {
    v = ToFiniteNumber(node);
  } catch (const ValueError&) {
    throw ValueError(allowed + Got(node));
  }
  if ((lo_open ? v <= lo : v < lo) || v > hi) throw ValueError(allowed + Got(node));
  return v;
}

long ToWholeIn(const YAML::Node& node, long lo, long hi) {
  const std::string allowed =
      "must be a whole number " + RangeText(static_cast<double>(lo), static_cast<double>(hi)) + " ";
  double v = 0.0;
  try {
    v = ToFiniteNumber(node);
  } catch (const ValueError&) {
    throw ValueError(allowed + Got(node));
  }
  if (std::floor(v) != v || v < static_cast<double>(lo) || v > static_cast<double>(hi))
    throw ValueError(allowed + Got(node));
  return static_cast<long>(v);
}

std::uint64_t ToSeed(const YAML::Node& node) {
  std::uint64_t v = 0;
  if (node.IsScalar() && ParseUint64(node.Scalar(), &v)) return v;
  // A whole number in another syntax (1e3, 1000.0) is the same seed.
  long whole = -1;
  try {
    whole = ToInteger(node);
  } catch (const ValueError&) {
  }
  if (whole < 0) throw ValueError(std::string(kSeedRange) + " " + Got(node));
  return static_cast<std::uint64_t>(whole);
}

std::string ToText(const YAML::Node& node) {
  if (!node.IsScalar()) throw ValueError("must be a text value " + Got(node));
  return node.Scalar();
}

}  // namespace asmc::app
