add_library(asmc_core
  platform.cc
  plant_registry.cc
  dynamics.cc
  trajectory.cc
  controller.cc
  metrics.cc
  simulator.cc
  ensemble.cc
  scenario.cc
  log_recorder.cc
  batch_simulator.cc
  reference_cache.cc
  reference_demand.cc
  batch_lanes_avx512.cc
  batch_lanes_avx2.cc
  batch_lanes_baseline.cc
  wire.cc
  format.cc)
add_library(asmc::core ALIAS asmc_core)
target_include_directories(asmc_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/asmc>)
target_compile_features(asmc_core PUBLIC cxx_std_20)
target_link_libraries(asmc_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE asmc_warnings)
# No fused multiply-add contraction: the lock-step batch (its AVX-512, AVX2
# and baseline builds) and the scalar loop must round every operation the
# same way (docs/simd.md).
target_compile_options(asmc_core PRIVATE -ffp-contract=off -fno-math-errno)
set_target_properties(asmc_core PROPERTIES EXPORT_NAME core)

install(TARGETS asmc_core asmc_warnings EXPORT asmcTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/asmc/core
  FILES_MATCHING PATTERN "*.h")
