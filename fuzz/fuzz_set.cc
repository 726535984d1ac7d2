// --set KEY=VALUE on a built-in scenario: one override per line of input.
#include <sstream>

#include "app/scenario_io.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  asmc::app::ScenarioRequest request;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string line; std::getline(in, line);) request.sets.push_back(line);
  return asmc::fuzz::Expect([&] { asmc::app::LoadScenario(request); });
}
