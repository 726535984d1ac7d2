// Gain-set JSON: the reader of --gains FILE, applied to a controller.
#include "app/gains_io.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string& path = asmc::fuzz::InputFile(data, size, ".json");
  return asmc::fuzz::Expect([&] {
    const asmc::app::GainsFile file = asmc::app::ReadGainsFile(path);
    asmc::ControllerConfig config;
    file.ApplyTo(config);
  });
}
