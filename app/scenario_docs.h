#pragma once
/// The table of scenario keys in docs/scenario.md, written from the schema
/// (`asmc scenarios --keys --markdown`): each key's meaning and unit from the
/// rows here, its default from paper-infinity's values as the schema reads
/// them back. A test fails when docs/scenario.md differs from it, when a key
/// of the schema has no row, or a row names no key.

#include <string>
#include <vector>

namespace asmc::app {

/// One row: its keys (full dotted names), their meaning with units, and a
/// default to show instead of the values ("" for the values).
struct KeyDoc {
  std::vector<std::string> keys;
  std::string meaning;
  std::string default_text;
};
const std::vector<KeyDoc>& ScenarioKeyDocs();

/// "key value" per line, every key of the schema, in the schema's order.
std::string ScenarioKeysList();
/// The markdown table, its header included.
std::string ScenarioKeysMarkdown();

}  // namespace asmc::app
