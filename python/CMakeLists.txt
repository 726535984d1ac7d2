# The Python package `asmc` (docs/python.md): python/asmc/*.py and the
# pybind11 extension asmc._core, built into build/<kind>/python/asmc/.
# It is built for Debian's /usr/bin/python3, whose packages (NumPy, SciPy,
# pandas, matplotlib, pytest) scripts/install_deps.sh installs; another
# interpreter can be named with -DPython3_EXECUTABLE=...
# Python3 and pybind11 are found by the top-level CMakeLists.txt.

set(ASMC_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/asmc)
pybind11_add_module(asmc_python MODULE module.cc)
set_target_properties(asmc_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${ASMC_PYTHON_DIR})
target_include_directories(asmc_python PRIVATE ${PROJECT_SOURCE_DIR})
# The jobs, not the command line: asmc::app, with identification linked in.
if(ASMC_BUILD_IDENTIFICATION)
  target_link_libraries(asmc_python PRIVATE asmc::app_identify)
else()
  target_link_libraries(asmc_python PRIVATE asmc::app)
endif()
target_link_libraries(asmc_python PRIVATE asmc::contact asmc_warnings)

# The package's Python files beside the extension.
file(GLOB ASMC_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/asmc/*)
set(ASMC_PYTHON_COPIES)
foreach(src ${ASMC_PYTHON_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${ASMC_PYTHON_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy ${src} ${ASMC_PYTHON_DIR}/${name}
                     DEPENDS ${src} VERBATIM)
  list(APPEND ASMC_PYTHON_COPIES ${ASMC_PYTHON_DIR}/${name})
endforeach()
add_custom_target(asmc_python_files ALL DEPENDS ${ASMC_PYTHON_COPIES})
add_dependencies(asmc_python asmc_python_files)

# cmake --install: where that python3 finds packages under the prefix
# (/usr/local/lib/python3.11/dist-packages for Debian's 3.11).
set(ASMC_PYTHON_INSTALL_DIR
    lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages
    CACHE STRING "Where cmake --install puts the asmc package, under the prefix")
install(DIRECTORY ${ASMC_PYTHON_DIR} DESTINATION ${ASMC_PYTHON_INSTALL_DIR})

if(ASMC_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python.pytest PROPERTIES
    LABELS python TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;ASMC_BINARY=$<TARGET_FILE:asmc>;ASMC_SOURCE=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
endif()
