# asmc_bench: Google Benchmark binary of the control loop (docs in the README).
add_executable(asmc_bench bench_main.cc)
# The benchmarks link the libraries only, never the front end.
target_link_libraries(asmc_bench PRIVATE asmc::core benchmark::benchmark asmc_warnings)
if(ASMC_BUILD_TUNING)
  target_link_libraries(asmc_bench PRIVATE asmc::tuning)
endif()
# The counting operator new/delete pair malloc/free; GCC cannot see that.
target_compile_options(asmc_bench PRIVATE -Wno-mismatched-new-delete)
if(ASMC_WITH_MUJOCO)
  target_sources(asmc_bench PRIVATE bench_contact.cc)
  target_link_libraries(asmc_bench PRIVATE asmc::contact)
endif()
if(ASMC_BUILD_IDENTIFICATION)
  target_sources(asmc_bench PRIVATE bench_identification.cc)
  target_link_libraries(asmc_bench PRIVATE asmc::identification)
endif()

# asmc_job_bench: whole jobs in-process, through the jobs of app/ (what a
# user runs, without the front end's printing and files).
if(ASMC_BUILD_IDENTIFICATION)
  add_executable(asmc_job_bench bench_jobs.cc)
  target_link_libraries(asmc_job_bench PRIVATE asmc::app_identify benchmark::benchmark asmc_warnings)
  target_compile_definitions(asmc_job_bench PRIVATE ASMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(ASMC_BUILD_TESTS)
    # One short job (two logs, no spread), so the benchmark is known to run.
    add_test(NAME JobBenchmarkSmoke COMMAND asmc_job_bench --benchmark_filter=BM_IdentifyHuskyFlooring/logs:2/spread:0
                                                           --benchmark_min_time=0.001)
    set_tests_properties(JobBenchmarkSmoke PROPERTIES LABELS bench TIMEOUT 120
                         FAIL_REGULAR_EXPRESSION "identify failed|ERROR OCCURRED")
  endif()
endif()

if(ASMC_BUILD_TESTS)
  # Smoke run: every benchmark once, briefly; a heap allocation in a timed
  # loop fails it. The self-test proves that check can fail.
  add_test(NAME BenchmarkSmoke COMMAND asmc_bench --benchmark_min_time=0.001)
  set_tests_properties(BenchmarkSmoke PROPERTIES LABELS bench TIMEOUT 300)
  add_test(NAME BenchmarkAllocationCheckCatchesAnAllocation
           COMMAND asmc_bench --self-test-allocation-check --benchmark_filter=AllocationCheckSelfTest --benchmark_min_time=0.001)
  set_tests_properties(BenchmarkAllocationCheckCatchesAnAllocation PROPERTIES LABELS bench WILL_FAIL TRUE)
  # Google Benchmark's display formats: JSON and CSV on stdout, not the
  # console table, for benchmarks whose counters differ; a bad one exits 2.
  add_test(NAME BenchmarkFormatJson
           COMMAND asmc_bench --benchmark_format=json --benchmark_filter=BM_PlantRhs|BM_ClosedLoop
                   --benchmark_min_time=0.001)
  set_tests_properties(BenchmarkFormatJson PROPERTIES LABELS bench
                       PASS_REGULAR_EXPRESSION "\"benchmarks\": \\[.*\"name\": \"BM_ClosedLoopPaperInfinity\""
                       FAIL_REGULAR_EXPRESSION "Benchmark +Time +CPU")
  add_test(NAME BenchmarkFormatCsv
           COMMAND asmc_bench --benchmark_format=csv --benchmark_filter=BM_PlantRhs|BM_ClosedLoop
                   --benchmark_min_time=0.001)
  set_tests_properties(BenchmarkFormatCsv PROPERTIES LABELS bench
                       PASS_REGULAR_EXPRESSION "name,iterations,real_time,cpu_time,time_unit.*\"steps_per_s\".*\"BM_PlantRhs\",[0-9]+,.*\"BM_ClosedLoopPaperInfinity\",[0-9]+,"
                       FAIL_REGULAR_EXPRESSION "Benchmark +Time +CPU")
  add_test(NAME BenchmarkFormatUnknownIsRefused COMMAND asmc_bench --benchmark_format=xml)
  set_tests_properties(BenchmarkFormatUnknownIsRefused PROPERTIES LABELS bench WILL_FAIL TRUE)
endif()

# asmc_export_bench: the step of the exported C controller (asmc export,
# docs/deploy.md), from a header generated at build time and compiled as a
# user would compile it (C99, -O2, no -march=native), in double and float.
set(ASMC_EXPORT_DIR ${CMAKE_CURRENT_BINARY_DIR}/export)
add_custom_command(
  OUTPUT ${ASMC_EXPORT_DIR}/asmc_controller.h
  COMMAND asmc export --gains ${CMAKE_CURRENT_SOURCE_DIR}/export_gains.json --out ${ASMC_EXPORT_DIR}
          --replay-duration 0.1 -q
  DEPENDS asmc ${CMAKE_CURRENT_SOURCE_DIR}/export_gains.json
  COMMENT "Exporting benchmarks/export_gains.json to C")
add_custom_target(asmc_export_header DEPENDS ${ASMC_EXPORT_DIR}/asmc_controller.h)
foreach(real double float)
  add_library(asmc_export_step_${real} OBJECT export_step.c)
  add_dependencies(asmc_export_step_${real} asmc_export_header)
  target_include_directories(asmc_export_step_${real} PRIVATE ${ASMC_EXPORT_DIR})
  target_compile_definitions(asmc_export_step_${real} PRIVATE ASMC_REAL=${real} ASMC_BENCH_SUFFIX=${real})
  target_compile_options(asmc_export_step_${real} PRIVATE -std=c99 -O2 -Wall -Wextra -pedantic -Werror)
endforeach()
add_executable(asmc_export_bench bench_export.cc $<TARGET_OBJECTS:asmc_export_step_double>
                                 $<TARGET_OBJECTS:asmc_export_step_float>)
target_link_libraries(asmc_export_bench PRIVATE benchmark::benchmark asmc_warnings m)
if(ASMC_BUILD_TESTS)
  add_test(NAME ExportBenchmarkSmoke COMMAND asmc_export_bench --benchmark_min_time=0.001)
  set_tests_properties(ExportBenchmarkSmoke PROPERTIES LABELS bench TIMEOUT 120)
endif()
