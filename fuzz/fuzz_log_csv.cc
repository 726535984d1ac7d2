// Numeric CSV: the table reader under every wheel log and waypoint file.
#include "app/file_io.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string& path = asmc::fuzz::InputFile(data, size, ".csv");
  return asmc::fuzz::Expect([&] { asmc::app::ReadCsv(path, "log"); });
}
