cmake_minimum_required(VERSION 3.20)
project(asmc VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Adaptive sliding mode control of differential-drive platforms: simulate, tune, identify, benchmark")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ASMC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ASMC_BUILD_BENCHMARKS "Build the Google Benchmark binary" ON)
option(ASMC_BUILD_TUNING "Build the NLopt tuning library" ON)
option(ASMC_BUILD_IDENTIFICATION "Build the Ceres identification library" ON)
option(ASMC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ASMC_FUZZ "Build the libFuzzer harnesses of the input readers (clang; scripts/fuzz.sh)" OFF)
# The Python package: on by default when pybind11 and Python's headers are
# there (for Debian's /usr/bin/python3 unless Python3_EXECUTABLE is given).
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(Python3_FOUND AND pybind11_FOUND)
  set(ASMC_PYTHON_DEFAULT ON)
else()
  set(ASMC_PYTHON_DEFAULT OFF)
endif()
option(ASMC_BUILD_PYTHON "Build the Python package asmc (pybind11; needs tuning)" ${ASMC_PYTHON_DEFAULT})
option(ASMC_UNITY_BUILD "Compile the front end and tuning as a few unity units (docs/build.md)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)

# asmc_unity(TARGET BATCH): compiles TARGET's sources BATCH to a unit. The
# front end's files each parse the same JSON, YAML and standard headers and
# compile the same inline functions of them; one unit does it once.
function(asmc_unity target batch)
  if(ASMC_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch})
    # GCC takes a unit's included .cc files for headers and warns of their
    # unnamed-namespace types in named classes, as it would in a header.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
    endif()
  endif()
endfunction()

# The installed package (find_package(asmc), docs/build.md): each library
# as asmc::NAME, and its folder's headers under include/asmc/FOLDER.
function(asmc_install target export_name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  install(TARGETS ${target} EXPORT asmcTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()
function(asmc_install_headers folder)
  install(CODE "set(ASMC_HEADER_SOURCE \"${PROJECT_SOURCE_DIR}/${folder}\")
set(ASMC_HEADER_DEST \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_INCLUDEDIR}/asmc/${folder}\")
include(\"${PROJECT_SOURCE_DIR}/cmake/install_headers.cmake\")")
endfunction()
# Where a library's headers are: the source tree while building, include/
# once installed (#include <asmc/core/scenario.h>).
set(ASMC_INCLUDE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# Warnings for our own targets only; no -march=native so binaries run on any x86-64.
add_library(asmc_warnings INTERFACE)
target_compile_options(asmc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

if(ASMC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # The lanes' loop is flattened into one function per instruction set for
  # speed; instrumented, that function takes GCC tens of minutes to compile.
  add_compile_definitions(ASMC_NO_FLATTEN)
endif()

if(ASMC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ASMC_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer in every unit, and the sanitizers that turn a
  # memory or arithmetic defect into a crash it reports.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -ffp-contract=off)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(ASMC_NO_FLATTEN)
endif()

if(ASMC_BUILD_PYTHON AND NOT (Python3_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "ASMC_BUILD_PYTHON=ON, but pybind11 or Python's headers were not found: install pybind11-dev "
                      "python3-dev python3-numpy (scripts/install_deps.sh)")
endif()
if(ASMC_BUILD_PYTHON AND NOT ASMC_BUILD_TUNING)
  message(FATAL_ERROR "ASMC_BUILD_PYTHON needs ASMC_BUILD_TUNING (asmc.evaluate scores on the tuner's members)")
endif()
if(ASMC_BUILD_PYTHON)
  # The extension links asmc's static libraries into a shared object.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

find_package(Eigen3 3.3 CONFIG REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(contact)
if(ASMC_BUILD_TUNING)
  find_package(NLopt CONFIG REQUIRED HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx)
  add_subdirectory(tuning)
endif()
if(ASMC_BUILD_IDENTIFICATION)
  find_package(Ceres CONFIG REQUIRED)
endif()
add_subdirectory(identification)
# MPI for ensembles across ranks (docs/cluster.md): ON when Open MPI is found.
find_package(MPI COMPONENTS CXX QUIET)
option(ASMC_WITH_MPI "Build the MPI module: mpirun -np N asmc tune|validate|stress" ${MPI_CXX_FOUND})
if(ASMC_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "ASMC_WITH_MPI=ON, but no MPI was found: install libopenmpi-dev (scripts/install_deps.sh)")
endif()
add_subdirectory(deploy)
add_subdirectory(cluster)
add_subdirectory(app)
add_subdirectory(cli)
if(ASMC_FUZZ)
  add_subdirectory(fuzz)
endif()



if(ASMC_BUILD_TESTS AND EXISTS ${PROJECT_SOURCE_DIR}/tests/CMakeLists.txt)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(ASMC_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(ASMC_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(benchmarks)
endif()


# Installed package so another project can find_package(asmc) and link asmc::core.
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/asmcConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/asmcConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/asmc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/asmcConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(EXPORT asmcTargets NAMESPACE asmc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/asmc)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/asmcConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/asmcConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/asmc)
