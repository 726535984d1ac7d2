# Front end: files, flags, plots. Nothing in core/ depends on it.
find_package(yaml-cpp CONFIG REQUIRED)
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

add_library(asmc_app STATIC
  config_schema.cc
  flags.cc
  cleanup.cc
  file_io.cc
  gains_io.cc
  scenario_io.cc
  run_output.cc
  params_io.cc
  plot.cc
  cmd_simulate.cc
  cmd_reproduce.cc
  ${ASMC_BUILTIN_CC})
if(ASMC_BUILD_TUNING)
  target_sources(asmc_app PRIVATE tune_config.cc job_io.cc cmd_tune.cc cmd_validate.cc cmd_stress.cc)
  target_link_libraries(asmc_app PUBLIC asmc::tuning)
  target_compile_definitions(asmc_app PUBLIC ASMC_WITH_TUNING=1)
endif()
if(ASMC_BUILD_IDENTIFICATION)
  target_sources(asmc_app PRIVATE log_io.cc params_document.cc cmd_identify.cc)
  target_link_libraries(asmc_app PUBLIC asmc::identification)
  target_compile_definitions(asmc_app PUBLIC ASMC_WITH_IDENTIFICATION=1)
endif()
add_library(asmc::app ALIAS asmc_app)
target_include_directories(asmc_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(asmc_app
  PUBLIC asmc::core yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE asmc_warnings)
target_compile_definitions(asmc_app PUBLIC ASMC_VERSION="${PROJECT_VERSION}")

add_executable(asmc main.cc)
target_link_libraries(asmc PRIVATE asmc::app CLI11::CLI11 asmc_warnings)
install(TARGETS asmc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
