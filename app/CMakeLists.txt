# The application layer between the libraries and every front end: the
# readers and writers of asmc's files (asmc_io) and the jobs (asmc_app).
# Nothing in core/, tuning/, identification/, deploy/ or cluster/ depends
# on it; cli/ and python/ are its clients.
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
# configurations, checkpoints): what the fuzz harnesses and the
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
  meter.cc
  signals.cc
  fields.cc
  run_output.cc
  ${ASMC_BUILTIN_CC})
if(ASMC_BUILD_TUNING)
  target_sources(asmc_io PRIVATE tune_config.cc job_io.cc)
  target_link_libraries(asmc_io PUBLIC asmc::tuning)
  target_compile_definitions(asmc_io PUBLIC ASMC_WITH_TUNING=1)
endif()
add_library(asmc::io ALIAS asmc_io)
asmc_unity(asmc_io 16)
target_include_directories(asmc_io PUBLIC ${ASMC_INCLUDE})
target_link_libraries(asmc_io
  PUBLIC asmc::core asmc_yaml_cpp nlohmann_json::nlohmann_json
  PRIVATE asmc_warnings)
target_compile_definitions(asmc_io PUBLIC ASMC_VERSION="${PROJECT_VERSION}")


# The jobs, on top of the readers and writers (app/jobs.h). The identify
# job and identify's readers are built into the identify module
# (app/identify_module.h) and its static twin, where Ceres is.
add_library(asmc_app STATIC
  hooks.h
  identify_loader.cc
  identify_options.cc
  module.cc
  simulate.cc
  reproduce.cc
  export.cc
  hil.cc
  pil.cc
  excite.cc)
if(ASMC_BUILD_TUNING)
  target_sources(asmc_app PRIVATE tune.cc validate.cc stress.cc adaptation_map.cc)
endif()
add_library(asmc::app ALIAS asmc_app)
asmc_unity(asmc_app 16)
# asmc hil builds this example client against the exported header; the
# installed package has it in share/asmc.
target_compile_definitions(asmc_app PUBLIC
  $<BUILD_INTERFACE:ASMC_HIL_CLIENT_SOURCE="${PROJECT_SOURCE_DIR}/examples/hil/asmc_hil_client.c">
  $<INSTALL_INTERFACE:ASMC_HIL_CLIENT_SOURCE="${CMAKE_INSTALL_FULL_DATADIR}/asmc/asmc_hil_client.c">)
install(FILES ${PROJECT_SOURCE_DIR}/examples/hil/asmc_hil_client.c DESTINATION ${CMAKE_INSTALL_DATADIR}/asmc)
if(ASMC_BUILD_IDENTIFICATION)
  target_compile_definitions(asmc_app PUBLIC ASMC_WITH_IDENTIFICATION=1)
  target_compile_definitions(asmc_app PRIVATE ASMC_IDENTIFY_MODULE="libasmc_identify.so")
endif()
target_link_libraries(asmc_app PUBLIC asmc::io asmc::deploy asmc::input_design asmc::cluster ${CMAKE_DL_LIBS}
                      PRIVATE asmc_warnings)
asmc_install(asmc_yaml_cpp yaml_cpp)
asmc_install(asmc_io io)
asmc_install(asmc_app app)
asmc_install_headers(app)

if(ASMC_BUILD_IDENTIFICATION)
  # The identify job and the readers of logs and params.json documents: in
  # the identify module and in asmc_app_identify (asmc::app_identify), the
  # static library for programs that link identification themselves (the
  # Python package, the benchmarks, a project of one's own).
  add_library(asmc_app_identify_objects OBJECT identify.cc log_io.cc params_document.cc)
  set_target_properties(asmc_app_identify_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
  asmc_unity(asmc_app_identify_objects 8)
  target_link_libraries(asmc_app_identify_objects PUBLIC asmc::app asmc_identification_objects PRIVATE asmc_warnings)
  add_library(asmc_app_identify STATIC $<TARGET_OBJECTS:asmc_app_identify_objects>)
  add_library(asmc::app_identify ALIAS asmc_app_identify)
  target_link_libraries(asmc_app_identify PUBLIC asmc::app asmc::identification)
  asmc_install(asmc_app_identify app_identify)
endif()
