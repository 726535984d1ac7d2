// `asmc identify` in asmc itself: loads libasmc_identify.so and runs the
// command there (cli/identify_module.h).

#include <dlfcn.h>

#include <string>

#include "cli/identify_module.h"
#include "cli/module.h"

namespace asmc::app {

int RunIdentify(const IdentifyArgs& args) {
  std::string why;
  void* module = LoadModule(ASMC_IDENTIFY_MODULE, false, &why);
  if (!module)
    throw InstallError("identify needs " + std::string(ASMC_IDENTIFY_MODULE) +
                        " beside asmc (or in ../lib/asmc; scripts/build.sh release builds it), which does not "
                        "load: " +
                        why);
  const auto entry = reinterpret_cast<AsmcIdentifyEntry>(::dlsym(module, "asmc_identify_module"));
  const IdentifyModule* m = entry ? entry() : nullptr;
  if (!m || m->abi != kIdentifyModuleAbi || m->args_size != sizeof(IdentifyArgs))
    throw InstallError(std::string(ASMC_IDENTIFY_MODULE) + " is of another asmc build; rebuild asmc");
  return m->run(args);
}

}  // namespace asmc::app
