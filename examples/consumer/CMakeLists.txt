# A project of one's own that uses the installed asmc package:
#   cmake --install build/release --prefix PREFIX
#   cmake -S examples/consumer -B consumer -DCMAKE_PREFIX_PATH=PREFIX && cmake --build consumer
# (tests/package_test.sh does this in the test command and checks the figures against asmc's).
cmake_minimum_required(VERSION 3.20)
project(asmc_consumer LANGUAGES CXX)
find_package(asmc 0.1 CONFIG REQUIRED)

# The simulator alone: asmc::core (Eigen, threads).
add_executable(simulate simulate.cc)
target_link_libraries(simulate PRIVATE asmc::core)
# A job of the application layer: asmc::app (and tuning, YAML, JSON with it).
add_executable(validate validate.cc)
target_link_libraries(validate PRIVATE asmc::app)
# This project's own core/ folder beside asmc's: asmc's headers are
# <asmc/core/...>, so they never include this one (core/scenario.h here
# stops the build if they do).
target_include_directories(simulate PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(validate PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
