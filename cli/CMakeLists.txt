# The command-line front end: flags (CLI11), printing, progress on the
# terminal, figures (gnuplot) and the HTML report, over the jobs of app/.
find_package(CLI11 CONFIG REQUIRED)

# The commands.
add_library(asmc_cli STATIC
  command_line.cc
  options.cc
  terminal.cc
  plot.cc
  report.cc
  cmd_simulate.cc
  cmd_reproduce.cc
  cmd_export.cc
  cmd_hil.cc
  cmd_excite.cc
  cmd_report.cc)
if(ASMC_BUILD_TUNING)
  target_sources(asmc_cli PRIVATE cmd_tune.cc cmd_validate.cc cmd_stress.cc cmd_map.cc)
endif()
add_library(asmc::cli ALIAS asmc_cli)
asmc_unity(asmc_cli 16)
# Its unnamed namespace holds the subcommands' Add functions and their own helpers.
set_source_files_properties(command_line.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(asmc_cli PUBLIC asmc::app asmc::cluster PRIVATE CLI11::CLI11 asmc_warnings)

add_executable(asmc main.cc)
target_link_libraries(asmc PRIVATE asmc::cli asmc::contact CLI11::CLI11 asmc_warnings)
if(ASMC_WITH_MPI)
  add_dependencies(asmc asmc_mpi)
endif()
install(TARGETS asmc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(ASMC_BUILD_IDENTIFICATION)
  # identify: the job (app/identify.cc), its command (cmd_identify.cc) and
  # identification with Ceres, in a module that resolves the rest of asmc
  # against the binary (which exports its symbols for it). asmc_identify_cli
  # holds the same code as a static library, for the tests that call the
  # command in-process.
  add_library(asmc_identify_cli_objects OBJECT cmd_identify.cc)
  set_target_properties(asmc_identify_cli_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(asmc_identify_cli_objects PUBLIC asmc::cli asmc_app_identify_objects PRIVATE asmc_warnings)
  add_library(asmc_identify_cli STATIC $<TARGET_OBJECTS:asmc_identify_cli_objects>
                                       $<TARGET_OBJECTS:asmc_app_identify_objects>)
  target_link_libraries(asmc_identify_cli PUBLIC asmc::cli asmc::identification)

  add_library(asmc_identify MODULE $<TARGET_OBJECTS:asmc_identify_cli_objects>
                                   $<TARGET_OBJECTS:asmc_app_identify_objects>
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
