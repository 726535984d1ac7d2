// A validate job through asmc::app: a gain file on fresh members under the
// conditions it records; prints the held-out objective and the failures.
//   validate GAINS.json MEMBERS SEED

#include <asmc/app/validate.h>

#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: validate GAINS.json MEMBERS SEED\n");
    return 2;
  }
  asmc::app::ValidateOptions options;
  options.gains = argv[1];
  options.ensemble = std::stoll(argv[2]);
  options.seed = argv[3];
  try {
    const asmc::app::ValidateSummary s = asmc::app::ValidateJob(options);
    const auto doc = s.Document();
    std::printf("objective %.17g\nfailures %d\n", doc["gains"]["objective"]["value"].get<double>(),
                doc["gains"]["failures"].get<int>());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "validate: %s\n", e.what());
    return 2;
  }
  return 0;
}
