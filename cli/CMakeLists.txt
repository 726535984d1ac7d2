# The command-line front end: flags (CLI11), printing, progress on the
# terminal, figures (gnuplot) and the HTML report, over the jobs of app/.
find_package(CLI11 CONFIG REQUIRED)

# The commands.
add_library(asmc_cli STATIC
  command_line.cc
  options.cc
  module.cc
  plot.cc
  report.cc
  cmd_simulate.cc
  cmd_reproduce.cc
  cmd_export.cc
  cmd_hil.cc
  cmd_excite.cc
  cmd_report.cc)
# asmc hil builds this example client against the exported header.
target_compile_definitions(asmc_cli PUBLIC
                           ASMC_HIL_CLIENT_SOURCE="${PROJECT_SOURCE_DIR}/examples/hil/asmc_hil_client.c")
if(ASMC_BUILD_TUNING)
  target_sources(asmc_cli PRIVATE cmd_tune.cc cmd_validate.cc cmd_stress.cc cmd_map.cc)
endif()
if(ASMC_BUILD_IDENTIFICATION)
  # asmc itself only loads the identify module (cli/identify_module.h).
  target_sources(asmc_cli PRIVATE identify_loader.cc)
  target_compile_definitions(asmc_cli PUBLIC ASMC_WITH_IDENTIFICATION=1)
  target_compile_definitions(asmc_cli PRIVATE ASMC_IDENTIFY_MODULE="libasmc_identify.so")
endif()
add_library(asmc::cli ALIAS asmc_cli)
asmc_unity(asmc_cli 16)
# Its unnamed namespace holds the subcommands' Add functions and their own helpers.
set_source_files_properties(command_line.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(asmc_cli PUBLIC asmc::app asmc::cluster ${CMAKE_DL_LIBS}
                      PRIVATE asmc::deploy CLI11::CLI11 asmc_warnings)

add_executable(asmc main.cc)
target_link_libraries(asmc PRIVATE asmc::cli CLI11::CLI11 asmc_warnings)
if(ASMC_WITH_MPI)
  add_dependencies(asmc asmc_mpi)
endif()
install(TARGETS asmc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(ASMC_BUILD_IDENTIFICATION)
  # identify: the command and identification with Ceres, in a module that
  # resolves the rest of asmc against the binary (which exports its symbols
  # for it). asmc_identify_cli holds the same code as a static library, for
  # the tests that call it in-process.
  add_library(asmc_identify_cli_objects OBJECT cmd_identify.cc ${PROJECT_SOURCE_DIR}/app/log_io.cc
                                              ${PROJECT_SOURCE_DIR}/app/params_document.cc)
  set_target_properties(asmc_identify_cli_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
  asmc_unity(asmc_identify_cli_objects 8)
  target_link_libraries(asmc_identify_cli_objects PUBLIC asmc::cli asmc_identification_objects PRIVATE asmc_warnings)
  add_library(asmc_identify_cli STATIC $<TARGET_OBJECTS:asmc_identify_cli_objects>)
  target_link_libraries(asmc_identify_cli PUBLIC asmc::cli asmc::identification)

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
