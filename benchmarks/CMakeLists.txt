# asmc_bench: Google Benchmark binary of the control loop (docs in the README).
add_executable(asmc_bench bench_main.cc)
# The benchmarks link the libraries only, never the front end.
target_link_libraries(asmc_bench PRIVATE asmc::core benchmark::benchmark asmc_warnings)
if(ASMC_BUILD_TUNING)
  target_link_libraries(asmc_bench PRIVATE asmc::tuning)
endif()
# The counting operator new/delete pair malloc/free; GCC cannot see that.
target_compile_options(asmc_bench PRIVATE -Wno-mismatched-new-delete)
if(ASMC_BUILD_IDENTIFICATION)
  target_sources(asmc_bench PRIVATE bench_identification.cc)
  target_link_libraries(asmc_bench PRIVATE asmc::identification)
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
