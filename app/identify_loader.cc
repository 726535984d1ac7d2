// Identification from the program: the registered module table, else
// libasmc_identify.so loaded (app/identify_module.h).

#include <dlfcn.h>

#include <string>

#include "app/identify_module.h"
#include "app/module.h"

#ifndef ASMC_IDENTIFY_MODULE
#define ASMC_IDENTIFY_MODULE "libasmc_identify.so"
#endif

namespace asmc::app {

namespace {
IdentifyModule g_linked{kIdentifyModuleAbi, 0, nullptr, nullptr, nullptr, nullptr};
}  // namespace

const IdentifyModule& IdentifyModuleTable() {
  if (g_linked.job) return g_linked;
  std::string why;
  void* module = LoadModule(ASMC_IDENTIFY_MODULE, false, &why);
  if (!module)
    throw InstallError("identify needs " + std::string(ASMC_IDENTIFY_MODULE) +
                       " beside asmc (or in ../lib/asmc; scripts/build.sh release builds it), which does not "
                       "load: " +
                       why);
  const auto entry = reinterpret_cast<AsmcIdentifyEntry>(::dlsym(module, "asmc_identify_module"));
  const IdentifyModule* m = entry ? entry() : nullptr;
  if (!m || m->abi != kIdentifyModuleAbi)
    throw InstallError(std::string(ASMC_IDENTIFY_MODULE) + " is of another asmc build; rebuild asmc");
  return *m;
}

void SetIdentifyRunner(const IdentifyModule& linked) { g_linked = linked; }

PlatformParams ConfiguredRobot(const std::string& config, const PlatformParams& start, RobotLimits* limits) {
  return IdentifyModuleTable().robot(config, start, limits);
}

nlohmann::json IdentifyConfigDefaults() {
  try {
    return nlohmann::json::parse(IdentifyModuleTable().defaults());
  } catch (const InstallError&) {
    return nlohmann::json::object();  // the help without defaults; running identify says why
  }
}

}  // namespace asmc::app
