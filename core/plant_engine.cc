#include "core/plant_engine.h"

#include <atomic>
#include <stdexcept>
#include <string>

namespace asmc {
namespace {
// Filled once at a program's start, read by every job: a table of
// implementations, not state of any job.
std::atomic<const PlantEngineImpl*> g_mujoco{nullptr};
PlantEngineImpl g_mujoco_impl;
}  // namespace

void RegisterPlantEngine(PlantEngine engine, const PlantEngineImpl& impl) {
  if (engine != PlantEngine::kMujoco) throw std::invalid_argument("the reduced engine is core's own");
  g_mujoco_impl = impl;
  g_mujoco.store(&g_mujoco_impl);
}

const PlantEngineImpl& PlantEngineOf(PlantEngine engine) {
  if (engine == PlantEngine::kMujoco)
    if (const PlantEngineImpl* impl = g_mujoco.load()) return *impl;
  throw std::invalid_argument(
      "plant.engine: mujoco: this asmc is built without MuJoCo; install libmujoco-dev (scripts/install_deps.sh "
      "installs it) and build again (the build finds it with find_package(mujoco))");
}

}  // namespace asmc
