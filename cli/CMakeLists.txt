# Front end: files, flags, plots. Nothing in core/ depends on it.
find_package(yaml-cpp CONFIG REQUIRED)
# yaml-cpp linked statically where Debian ships its archive: one shared
# library fewer to load at every start (results/benchmarks/startup.md).
# Not with the Python package: its extension is a shared object, and
# Debian's archive is not position-independent.
if(NOT ASMC_BUILD_PYTHON)
  find_library(ASMC_YAML_CPP_STATIC NAMES libyaml-cpp.a)
else()
  unset(ASMC_YAML_CPP_STATIC CACHE)
endif()
if(ASMC_YAML_CPP_STATIC)
  add_library(asmc_yaml_cpp INTERFACE)
  target_link_libraries(asmc_yaml_cpp INTERFACE ${ASMC_YAML_CPP_STATIC})
  get_target_property(ASMC_YAML_CPP_INCLUDE yaml-cpp INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(asmc_yaml_cpp SYSTEM INTERFACE ${ASMC_YAML_CPP_INCLUDE})
else()
  add_library(asmc_yaml_cpp INTERFACE)
  target_link_libraries(asmc_yaml_cpp INTERFACE yaml-cpp)
endif()
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

file(GLOB ASMC_SCENARIO_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
list(SORT ASMC_SCENARIO_FILES)
string(REPLACE ";" "|" ASMC_SCENARIO_LIST "${ASMC_SCENARIO_FILES}")
set(ASMC_BUILTIN_CC ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cc)
add_custom_command(OUTPUT ${ASMC_BUILTIN_CC}
  COMMAND ${CMAKE_COMMAND} -DINPUTS=${ASMC_SCENARIO_LIST} -DOUTPUT=${ASMC_BUILTIN_CC}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_scenarios.cmake
  DEPENDS ${ASMC_SCENARIO_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_scenarios.cmake
  COMMENT "Embedding built-in scenarios"
  VERBATIM)

# The readers and writers of asmc's files (scenarios, gains, parameters,
# configurations, checkpoints, plots): what the fuzz harnesses and the
# in-process tests need, without the commands, so that the sanitizer build
# compiles no command it does not run.
add_library(asmc_io STATIC
  config_schema.cc
  cleanup.cc
  file_io.cc
  gains_io.cc
  scenario_io.cc
  scenario_docs.cc
  params_io.cc
  plot.cc
  meter.cc
  report.cc
  ${ASMC_BUILTIN_CC})
if(ASMC_BUILD_TUNING)
  target_sources(asmc_io PRIVATE tune_config.cc job_io.cc)
  target_link_libraries(asmc_io PUBLIC asmc::tuning)
  target_compile_definitions(asmc_io PUBLIC ASMC_WITH_TUNING=1)
endif()
add_library(asmc::io ALIAS asmc_io)
asmc_unity(asmc_io 16)
target_include_directories(asmc_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(asmc_io
  PUBLIC asmc::core asmc_yaml_cpp nlohmann_json::nlohmann_json
  PRIVATE asmc_warnings)
target_compile_definitions(asmc_io PUBLIC ASMC_VERSION="${PROJECT_VERSION}")

# The commands.
add_library(asmc_app STATIC
  command_line.cc
  options.cc
  module.cc
  run_output.cc
  cmd_simulate.cc
  cmd_reproduce.cc
  cmd_export.cc
  cmd_hil.cc
  cmd_excite.cc
  cmd_report.cc)
# asmc hil builds this example client against the exported header.
target_compile_definitions(asmc_app PUBLIC
                           ASMC_HIL_CLIENT_SOURCE="${PROJECT_SOURCE_DIR}/examples/hil/asmc_hil_client.c")
if(ASMC_BUILD_TUNING)
  target_sources(asmc_app PRIVATE cmd_tune.cc cmd_validate.cc cmd_stress.cc cmd_map.cc)
endif()
if(ASMC_BUILD_IDENTIFICATION)
  # asmc itself only loads the identify module (cli/identify_module.h).
  target_sources(asmc_app PRIVATE identify_loader.cc)
  target_compile_definitions(asmc_app PUBLIC ASMC_WITH_IDENTIFICATION=1)
  target_compile_definitions(asmc_app PRIVATE ASMC_IDENTIFY_MODULE="libasmc_identify.so")
endif()
add_library(asmc::app ALIAS asmc_app)
asmc_unity(asmc_app 16)
# Its unnamed namespace holds the subcommands' Add functions and their own helpers.
set_source_files_properties(command_line.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(asmc_app PUBLIC asmc::io asmc::cluster ${CMAKE_DL_LIBS}
                      PRIVATE asmc::deploy CLI11::CLI11 asmc_warnings)

add_executable(asmc main.cc)
target_link_libraries(asmc PRIVATE asmc::app CLI11::CLI11 asmc_warnings)
if(ASMC_WITH_MPI)
  add_dependencies(asmc asmc_mpi)
endif()
install(TARGETS asmc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(ASMC_BUILD_IDENTIFICATION)
  # identify: the command and identification with Ceres, in a module that
  # resolves the rest of asmc against the binary (which exports its symbols
  # for it). asmc_identify_cli holds the same code as a static library, for
  # the tests that call it in-process.
  add_library(asmc_identify_cli_objects OBJECT cmd_identify.cc log_io.cc params_document.cc)
  set_target_properties(asmc_identify_cli_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
  asmc_unity(asmc_identify_cli_objects 8)
  target_link_libraries(asmc_identify_cli_objects PUBLIC asmc::app asmc_identification_objects PRIVATE asmc_warnings)
  add_library(asmc_identify_cli STATIC $<TARGET_OBJECTS:asmc_identify_cli_objects>)
  target_link_libraries(asmc_identify_cli PUBLIC asmc::app asmc::identification)

  add_library(asmc_identify MODULE $<TARGET_OBJECTS:asmc_identify_cli_objects>
                                   $<TARGET_OBJECTS:asmc_identification_objects>)
  target_link_libraries(asmc_identify PRIVATE Ceres::ceres)
  set_target_properties(asmc_identify PROPERTIES OUTPUT_NAME asmc_identify PREFIX lib SUFFIX .so)
  set_target_properties(asmc PROPERTIES ENABLE_EXPORTS ON)
  # The module takes yaml-cpp from the binary (the archive is not PIC), so
  # the binary holds all of it, not only what it calls itself.
  if(ASMC_YAML_CPP_STATIC)
    target_link_options(asmc PRIVATE "LINKER:--whole-archive,${ASMC_YAML_CPP_STATIC},--no-whole-archive")
  endif()
  install(TARGETS asmc_identify LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/asmc)
endif()
