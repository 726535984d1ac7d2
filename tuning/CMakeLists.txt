# Robust tuning with NLopt (the C++ library with every algorithm in it).
add_library(asmc_tuning
  parameter_space.cc
  objective.cc
  search.cc
  tuner.cc
  validation.cc
  stress.cc
  robust.cc
  candidates.cc
  paired_test.cc
  adaptation_map.cc)
add_library(asmc::tuning ALIAS asmc_tuning)
asmc_unity(asmc_tuning 8)
target_link_libraries(asmc_tuning PUBLIC asmc::core PRIVATE NLopt::nlopt_cxx asmc_warnings)
target_compile_features(asmc_tuning PUBLIC cxx_std_20)

asmc_install(asmc_tuning tuning)
asmc_install_headers(tuning)
