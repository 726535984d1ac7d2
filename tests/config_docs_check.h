#pragma once
// The check of a config file's key table (app/scenario_docs.h), shared by
// the tests of the configs (scenario_io_test, log_io_test).

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/scenario_docs.h"

namespace asmc::app {

/// Every key of the schema is documented by exactly one of its rows, every
/// row names a key, and `doc` holds the table the rows make.
template <typename T>
void ExpectTheDocumentedTable(const std::string& config, const ConfigSchema<T>& schema, const T& defaults_of,
                              const std::string& doc) {
  const std::vector<KeyDoc>& rows = schema.Docs();
  const std::vector<std::string> keys = schema.Keys();
  const nlohmann::json defaults = schema.ToDocument(defaults_of);
  for (const std::string& k : keys) {
    bool ambiguous = false;
    EXPECT_NE(DocumentingRow(rows, k, &ambiguous), nullptr)
        << config << " key " << k << (ambiguous ? " is documented by two rows alike" : " has no row");
  }
  for (const KeyDoc& row : rows)
    EXPECT_TRUE(std::any_of(keys.begin(), keys.end(), [&](const std::string& k) { return DocumentingRow(rows, k) == &row; }))
        << config << ": the row of " << row.keys.front() << " documents no key";
  std::ifstream in(std::string(ASMC_SOURCE_DIR) + "/" + doc);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find(KeysMarkdown(rows, defaults)), std::string::npos)
      << doc << " differs from `asmc scenarios --keys --markdown --config " << config << "`; write it again";
}

}  // namespace asmc::app
