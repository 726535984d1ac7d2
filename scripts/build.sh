#!/usr/bin/env bash
# Configures and builds one flavour of asmc with CMake.
#   scripts/build.sh release [TARGET...]
#                              -> build/release (Release, no -march=native, CMake's default
#                                 generator, Unix Makefiles, so that the test command proves
#                                 the build a user gets from a plain `cmake -S . -B build`);
#                                 all targets, or only those named (the main job builds only asmc)
#   scripts/build.sh asan      -> build/asan (clang, AddressSanitizer + UBSan: the core tests and
#                                 the libFuzzer harnesses of the input readers)
set -euo pipefail
cd "$(dirname "$0")/.."
flavour=${1:-release}
shift || true
jobs=${ASMC_JOBS:-$(nproc)}
case "$flavour" in
  release)
    # A folder configured with another generator (earlier versions used Ninja) starts afresh.
    if [[ -f build/release/CMakeCache.txt ]] && ! grep -q '^CMAKE_GENERATOR:INTERNAL=Unix Makefiles' build/release/CMakeCache.txt; then
      rm -rf build/release
    fi
    cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release >/dev/null
    if [[ $# -gt 0 ]]; then
      cmake --build build/release -j "$jobs" --target "$@"
    else
      cmake --build build/release -j "$jobs"
    fi
    ;;
  asan)
    # Ninja here: this flavour builds only the core tests and the harnesses.
    # A folder configured for another compiler (earlier versions used g++) starts afresh.
    if [[ -f build/asan/CMakeCache.txt ]] && ! grep -q '^CMAKE_CXX_COMPILER:.*clang' build/asan/CMakeCache.txt; then
      rm -rf build/asan
    fi
    # Line tables are all a sanitizer's report needs (file and line of each
    # frame); full debug information took about a third longer to compile.
    cmake -S . -B build/asan -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
      -DASMC_FUZZ=ON -DASMC_BUILD_IDENTIFICATION=OFF -DASMC_BUILD_BENCHMARKS=OFF -DASMC_BUILD_PYTHON=OFF >/dev/null
    cmake --build build/asan -j "$jobs" --target core_tests fuzz_harnesses
    ;;
  *)
    echo "scripts/build.sh: unknown flavour '$flavour' (release or asan)" >&2
    exit 2
    ;;
esac
