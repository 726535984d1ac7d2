# Identification from logs with Ceres. The autodiff residuals live in two
# translation units (equation_error.cc, output_error.cc): they dominate the
# build time.
add_library(asmc_identification
  parameters.cc
  differentiator.cc
  equation_error.cc
  output_error.cc
  identify.cc
  prediction.cc
  evidence.cc
  log_adapt.cc)
add_library(asmc::identification ALIAS asmc_identification)
target_link_libraries(asmc_identification PUBLIC asmc::core Ceres::ceres PRIVATE asmc_warnings)
target_compile_features(asmc_identification PUBLIC cxx_std_20)
