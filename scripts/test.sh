#!/usr/bin/env bash
# The test command: installs the dependencies, builds, and runs every test;
# then runs the core tests again under AddressSanitizer and UBSan (clang),
# and each fuzz harness of the input readers for 3 seconds.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh release
ctest --test-dir build/release -j "$(nproc)" --output-on-failure
scripts/build.sh asan
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build/asan -L core -j "$(nproc)" --output-on-failure
scripts/fuzz.sh 3
echo "test.sh: all tests passed (release build, core tests under ASan/UBSan, fuzz harnesses)"
