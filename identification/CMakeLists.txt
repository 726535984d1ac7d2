# Input design (input_design.cc) needs the core only: it is a library of
# its own, built with or without Ceres, which asmc links without loading
# the identify module.
add_library(asmc_input_design STATIC input_design.cc)
add_library(asmc::input_design ALIAS asmc_input_design)
target_link_libraries(asmc_input_design PUBLIC asmc::core PRIVATE asmc_warnings)
asmc_install(asmc_input_design input_design)
asmc_install_headers(identification)
if(NOT ASMC_BUILD_IDENTIFICATION)
  return()
endif()

# Identification from logs with Ceres. The autodiff residuals live in two
# translation units (equation_error.cc, output_error.cc): they dominate the
# build time.
# Its objects go into the static library (tests, benchmarks) and into the
# identify module of asmc (cli/identify_module.h), which must be PIC.
add_library(asmc_identification_objects OBJECT
  parameters.cc
  differentiator.cc
  equation_error.cc
  output_error.cc
  identify.cc
  prediction.cc
  evidence.cc
  log_adapt.cc)
set_target_properties(asmc_identification_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(asmc_identification_objects PUBLIC asmc::core Ceres::ceres PRIVATE asmc_warnings)
target_compile_features(asmc_identification_objects PUBLIC cxx_std_20)

add_library(asmc_identification STATIC $<TARGET_OBJECTS:asmc_identification_objects>)
add_library(asmc::identification ALIAS asmc_identification)
target_link_libraries(asmc_identification PUBLIC asmc::core Ceres::ceres)
target_compile_features(asmc_identification PUBLIC cxx_std_20)
asmc_install(asmc_identification identification)
