#pragma once
/// The tables of keys in the docs, written from the schemas (`asmc scenarios
/// --keys --markdown [--config tune|stress|identify]`): each key's meaning
/// and unit from the schema's own rows (ConfigSchema::Document, beside the
/// keys they document), its default from the defaults as the schema reads
/// them back (paper-infinity's values for a scenario). A test fails
/// when a doc (docs/scenario.md, docs/tuning.md, docs/identification.md)
/// differs from its table, when a key of a schema has no row, or a row
/// names no key.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/config_schema.h"

namespace asmc::app {

/// The scenario schema's rows.
const std::vector<KeyDoc>& ScenarioKeyDocs();

/// How well the row documents `key`: 0 not at all; else the number of
/// characters its key or pattern fixes (a key named whole scores most).
std::size_t RowDocuments(const KeyDoc& row, const std::string& key);
/// The row that documents `key`: the one naming it, else the pattern that
/// fixes the most of it; null when none does, or when two tie
/// (`*ambiguous` then says so).
const KeyDoc* DocumentingRow(const std::vector<KeyDoc>& rows, const std::string& key, bool* ambiguous = nullptr);

/// The markdown table of `rows`, its header included, with the defaults of
/// the keys read from `defaults` (a document of the schema's getters).
std::string KeysMarkdown(const std::vector<KeyDoc>& rows, const nlohmann::json& defaults);

/// "key value" per line, every key of the schema, in the schema's order.
std::string ScenarioKeysList();
/// The markdown table, its header included.
std::string ScenarioKeysMarkdown();

/// docs/metrics.md's table of the run metrics, from core/metrics.h's rows
/// (`asmc scenarios --metrics`), its header included.
std::string MetricsMarkdown();

}  // namespace asmc::app
