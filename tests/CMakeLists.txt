include(GoogleTest)

# The front end's tests drive files and processes; what they call is built
# optimised in the libraries, so their own code compiles at -O1 (a third
# less compile time than -O3, the same run time).
function(asmc_front_end_test name label)
  if(label STREQUAL "cli" OR label STREQUAL "mpi")
    target_compile_options(${name} PRIVATE -O1)
  endif()
endfunction()

# Core tests: physics and contracts of the model, controllers, simulator,
# metrics and ensembles. Labelled "core"; the sanitizer build runs them.
function(asmc_test name)
  cmake_parse_arguments(T "" "LABEL" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main asmc_warnings)
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
  asmc_front_end_test(${name} ${T_LABEL})
endfunction()

# Every program the build, the main job and the tests call is one that
# scripts/install_deps.sh brings, or that a minimal Debian 12 has.
add_test(NAME InstallScriptBringsEveryProgram
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_deps_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(InstallScriptBringsEveryProgram PROPERTIES LABELS build)

# The installed package: a consumer built with find_package(asmc) against a
# scratch prefix gives asmc's own figures (examples/consumer/).
add_test(NAME InstalledPackageBuildsAConsumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(InstalledPackageBuildsAConsumer PROPERTIES LABELS build TIMEOUT 600)

asmc_test(platform_test LABEL core LIBS asmc::core)
asmc_test(dynamics_test LABEL core LIBS asmc::core)
asmc_test(trajectory_test LABEL core LIBS asmc::core)
asmc_test(controller_test LABEL core LIBS asmc::core)
asmc_test(simulator_test LABEL core LIBS asmc::core)
# Its counting operator new/delete pair malloc/free; GCC cannot see that.
target_compile_options(simulator_test PRIVATE -Wno-mismatched-new-delete)
asmc_test(ensemble_test LABEL core LIBS asmc::core)
asmc_test(noise_test LABEL core LIBS asmc::core)
asmc_test(law_battery_test LABEL core LIBS asmc::core)
target_compile_options(law_battery_test PRIVATE -Wno-mismatched-new-delete)
asmc_test(paper_scenarios_test LABEL core LIBS asmc::io)
asmc_test(field_model_test LABEL core LIBS asmc::core)
asmc_test(adaptation_test LABEL core LIBS asmc::core)
asmc_test(friction_test LABEL core LIBS asmc::core)
asmc_test(format_test LABEL core LIBS asmc::core)
asmc_test(reference_demand_test LABEL core LIBS asmc::core)
asmc_test(deploy_test LABEL core LIBS asmc::deploy)
asmc_test(layering_test LABEL core LIBS)
target_compile_definitions(layering_test PRIVATE ASMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(ASMC_BUILD_TUNING)
  asmc_test(tuning_test LABEL tuning LIBS asmc::tuning)
  asmc_test(robust_tuning_test LABEL tuning LIBS asmc::tuning)
endif()

if(ASMC_BUILD_IDENTIFICATION)
  asmc_test(identification_test LABEL identification LIBS asmc::identification)
  asmc_test(log_io_test LABEL cli LIBS asmc_identify_cli)
  target_compile_definitions(log_io_test PRIVATE ASMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

asmc_test(scenario_io_test LABEL cli LIBS asmc::io)
# The MuJoCo engine against physics (docs/contact.md), where MuJoCo is found.
if(ASMC_WITH_MUJOCO)
  asmc_test(contact_test LABEL contact LIBS asmc::contact asmc::io)
endif()
target_compile_definitions(scenario_io_test PRIVATE ASMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
asmc_test(cli_test LABEL cli LIBS asmc::cli)
if(ASMC_WITH_MUJOCO)
  target_compile_definitions(cli_test PRIVATE ASMC_WITH_MUJOCO=1)  # the MuJoCo cases run where it is built
endif()
target_compile_definitions(cli_test PRIVATE ASMC_BINARY="$<TARGET_FILE:asmc>"
                                            ASMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The binaries the test runs are target dependencies, so that every generator
# (Ninja and the default Unix Makefiles) builds them first; Ninja still
# compiles the test's objects while they link. LINK_DEPENDS relinks the test
# when they change.
add_dependencies(cli_test asmc)
set_property(TARGET cli_test APPEND PROPERTY LINK_DEPENDS $<TARGET_FILE:asmc>)
if(ASMC_BUILD_IDENTIFICATION)
  add_dependencies(cli_test asmc_identify)  # asmc identify loads it
  set_property(TARGET cli_test APPEND PROPERTY LINK_DEPENDS $<TARGET_FILE:asmc_identify>)
endif()

# Everything labelled "core", for the sanitizer build of the test command.
add_custom_target(core_tests DEPENDS
  platform_test dynamics_test trajectory_test controller_test simulator_test ensemble_test noise_test
  law_battery_test paper_scenarios_test field_model_test adaptation_test friction_test format_test
  reference_demand_test deploy_test layering_test)

# asmc under mpirun (docs/cluster.md), labelled "mpi".
if(ASMC_WITH_MPI AND MPIEXEC_EXECUTABLE)
  find_package(nlohmann_json CONFIG REQUIRED)
  add_executable(mpi_test mpi_test.cc)
  target_include_directories(mpi_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(mpi_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main asmc_warnings)
  asmc_front_end_test(mpi_test mpi)
  target_compile_definitions(mpi_test PRIVATE ASMC_BINARY="$<TARGET_FILE:asmc>"
                                              ASMC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(mpi_test asmc)
  set_property(TARGET mpi_test APPEND PROPERTY LINK_DEPENDS $<TARGET_FILE:asmc>)
  gtest_discover_tests(mpi_test PROPERTIES LABELS mpi RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)
endif()
