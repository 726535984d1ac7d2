// Scenario YAML: the reader of --scenario FILE, with its schema checks.
#include "app/scenario_io.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  asmc::app::ScenarioRequest request;
  request.scenario = asmc::fuzz::InputFile(data, size, ".yaml");
  return asmc::fuzz::Expect([&] { asmc::app::LoadScenario(request); });
}
