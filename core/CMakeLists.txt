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
  format.cc
  contact.cc
  faults.cc
  plant_engine.cc)
add_library(asmc::core ALIAS asmc_core)
target_include_directories(asmc_core PUBLIC ${ASMC_INCLUDE})
target_compile_features(asmc_core PUBLIC cxx_std_20)
target_link_libraries(asmc_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE asmc_warnings)
# No fused multiply-add contraction: the lock-step batch (its AVX-512, AVX2
# and baseline builds) and the scalar loop must round every operation the
# same way (docs/simd.md). PUBLIC: the step and the lanes are inline
# templates in the headers, compiled again in every consumer, which must
# round them as the library does (a consumer's -march=native with FMA would
# otherwise fuse them and change the bits).
target_compile_options(asmc_core PUBLIC -ffp-contract=off PRIVATE -fno-math-errno)

asmc_install(asmc_core core)
asmc_install(asmc_warnings warnings)
asmc_install_headers(core)
