# MPI (docs/cluster.md): the runtime that deals an ensemble's members over
# the ranks of a job and puts their metrics back in order. Its MPI calls sit
# in a module (libasmc_mpi.so) that asmc loads only when an MPI launcher
# starts it, so a plain run never loads libmpi.
add_library(asmc_cluster STATIC cluster.cc)
add_library(asmc::cluster ALIAS asmc_cluster)
target_include_directories(asmc_cluster PUBLIC ${ASMC_INCLUDE})
target_link_libraries(asmc_cluster PUBLIC asmc::core ${CMAKE_DL_LIBS} PRIVATE asmc_warnings)
if(ASMC_WITH_MPI)
  add_library(asmc_mpi MODULE mpi_transport.cc)
  target_include_directories(asmc_mpi PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(asmc_mpi PRIVATE MPI::MPI_CXX asmc_warnings)
  set_target_properties(asmc_mpi PROPERTIES CXX_VISIBILITY_PRESET hidden)
  # asmc loads it from beside its binary (cli/module.h).
  set_target_properties(asmc_mpi PROPERTIES OUTPUT_NAME asmc_mpi PREFIX lib SUFFIX .so
                                            LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/cli)
  target_compile_definitions(asmc_cluster PRIVATE ASMC_MPI_MODULE="libasmc_mpi.so")
  install(TARGETS asmc_mpi LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/asmc)
endif()

# Its header only: asmc::app names cluster::RankFailure.
asmc_install(asmc_cluster cluster)
asmc_install_headers(cluster)
