# Deployment: the controller as dependency-free C (c_export) and the plant
# side of a hardware-in-the-loop session over UDP (hil_plant). The commands
# export, hil and plant-server (cli/) read the files and print; this is
# what they run.
add_library(asmc_deploy STATIC c_export.cc hil_plant.cc pil.cc)
add_library(asmc::deploy ALIAS asmc_deploy)
target_include_directories(asmc_deploy PUBLIC ${ASMC_INCLUDE})
target_link_libraries(asmc_deploy PUBLIC asmc::core PRIVATE asmc_warnings)
target_compile_definitions(asmc_deploy PRIVATE ASMC_VERSION="${PROJECT_VERSION}")

asmc_install(asmc_deploy deploy)
asmc_install_headers(deploy)
