#include "contact/engine.h"

// A build without MuJoCo (libmujoco-dev not found at configure time):
// nothing to register, and `plant.engine: mujoco` is refused with how to
// get it (core/plant_engine.cc).
namespace asmc::contact {

void RegisterEngines() {}
bool HaveMujoco() { return false; }
std::string MujocoVersion() { return {}; }

}  // namespace asmc::contact
