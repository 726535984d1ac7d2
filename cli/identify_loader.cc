// `asmc identify` in asmc itself: loads libasmc_identify.so and runs the
// command there (cli/identify_module.h).

#include <dlfcn.h>

#include <string>

#include "cli/identify_module.h"
#include "cli/module.h"

namespace asmc::app {

namespace {

IdentifyModule g_linked{kIdentifyModuleAbi, sizeof(IdentifyArgs), nullptr, nullptr, nullptr};

const IdentifyModule& Module() {
  if (g_linked.run) return g_linked;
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
  return *m;
}

}  // namespace

void SetIdentifyRunner(const IdentifyModule& linked) { g_linked = linked; }

int RunIdentify(const IdentifyArgs& args) { return Module().run(args); }

PlatformParams ConfiguredRobot(const std::string& config, const PlatformParams& start, RobotLimits* limits) {
  return Module().robot(config, start, limits);
}

nlohmann::json IdentifyConfigDefaults() {
  try {
    return nlohmann::json::parse(Module().defaults());
  } catch (const InstallError&) {
    return nlohmann::json::object();  // the help without defaults; running identify says why
  }
}

}  // namespace asmc::app
