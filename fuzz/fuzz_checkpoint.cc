// Checkpoint JSON: the reader of --resume. A JSON object gets a correct
// checksum and its own fingerprints as the expected ones first, so the
// fuzzer reaches the reading of the records, not only the checksum test.
#include <nlohmann/json.hpp>

#include "app/job_io.h"
#include "app/tune_config.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  asmc::app::Checkpoint expected;
  expected.kind = "tune";
  std::string text(reinterpret_cast<const char*>(data), size);
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_object()) {
    auto doc = j;
    doc.erase("checksum");
    const std::string checksum = asmc::app::Fingerprint(doc);
    doc["checksum"] = checksum;
    if (doc.contains("scenario_fingerprint") && doc["scenario_fingerprint"].is_string())
      expected.scenario_fp = doc["scenario_fingerprint"].get<std::string>();
    if (doc.contains("job_fingerprint") && doc["job_fingerprint"].is_string())
      expected.job_fp = doc["job_fingerprint"].get<std::string>();
    if (doc.contains("kind") && doc["kind"].is_string()) expected.kind = doc["kind"].get<std::string>();
    text = doc.dump();
  }
  const std::string& path =
      asmc::fuzz::InputFile(reinterpret_cast<const uint8_t*>(text.data()), text.size(), ".ck.json");
  return asmc::fuzz::Expect([&] { asmc::app::ReadCheckpoint(path, expected); });
}
