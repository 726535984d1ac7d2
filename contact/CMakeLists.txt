# The MuJoCo plant engine (docs/contact.md). Found with MuJoCo's own CMake
# package (Debian: libmujoco-dev, which scripts/install_deps.sh installs);
# without it asmc_contact registers nothing and a scenario with
# plant.engine: mujoco is refused with how to get it.
find_package(mujoco CONFIG QUIET)
option(ASMC_WITH_MUJOCO "Build the MuJoCo plant engine (plant.engine: mujoco)" ${mujoco_FOUND})
if(ASMC_WITH_MUJOCO AND NOT mujoco_FOUND)
  message(FATAL_ERROR "ASMC_WITH_MUJOCO is ON but MuJoCo was not found: install libmujoco-dev")
endif()
if(ASMC_WITH_MUJOCO)
  message(STATUS "asmc: MuJoCo ${mujoco_VERSION} found: plant.engine: mujoco is built")
  add_library(asmc_contact engine.cc)
  target_link_libraries(asmc_contact PUBLIC asmc_core PRIVATE mujoco::mujoco asmc_warnings)
  # PUBLIC: engine.h declares the MuJoCo plant only where it is built.
  target_compile_definitions(asmc_contact PUBLIC ASMC_WITH_MUJOCO=1)
else()
  message(STATUS "asmc: built without MuJoCo (libmujoco-dev not found, or ASMC_WITH_MUJOCO=OFF): plant.engine: mujoco is refused")
  add_library(asmc_contact register_none.cc)
  target_link_libraries(asmc_contact PUBLIC asmc_core PRIVATE asmc_warnings)
endif()
add_library(asmc::contact ALIAS asmc_contact)
asmc_install(asmc_contact contact)
asmc_install_headers(contact)
