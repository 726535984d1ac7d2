// params.json: the reader of --plant and --nominal, plant and ensemble.
#include "app/params_io.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string& path = asmc::fuzz::InputFile(data, size, ".json");
  return asmc::fuzz::Expect([&] {
    asmc::PlatformParams plant;
    asmc::GaussianUncertainty gaussian;
    asmc::app::ApplyParamsFile(path, plant, &gaussian);
  });
}
