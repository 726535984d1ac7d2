# libFuzzer harnesses of the input readers (clang only; scripts/fuzz.sh
# configures build/fuzz with them and runs each).
add_custom_target(fuzz_harnesses)
foreach(name scenario set gains params checkpoint log_csv)
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_link_libraries(fuzz_${name} PRIVATE asmc::io)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_harnesses fuzz_${name})
endforeach()
