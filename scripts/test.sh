#!/usr/bin/env bash
# The test command: installs the dependencies, builds, and runs every test;
# then runs the core tests again under AddressSanitizer and UBSan (clang),
# and each fuzz harness of the input readers for 3 seconds.
set -euo pipefail
cd "$(dirname "$0")/.."
# Seconds each phase took, printed at the end (the test command's time is
# one of the figures results/README.md reports).
phases=""
phase() {  # phase LABEL COMMAND...
  local label=$1 start=$SECONDS
  shift
  "$@"
  phases+="${phases:+, }$label $((SECONDS - start)) s"
}
phase packages scripts/install_deps.sh
phase "release build" scripts/build.sh release
phase tests ctest --test-dir build/release -j "$(nproc)" --output-on-failure
phase "sanitizer build" scripts/build.sh asan
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
phase "sanitizer tests" ctest --test-dir build/asan -L core -j "$(nproc)" --output-on-failure
unset ASAN_OPTIONS UBSAN_OPTIONS
phase fuzzing scripts/fuzz.sh 3
echo "test.sh: all tests passed (release build, core tests under ASan/UBSan, fuzz harnesses) in $SECONDS s"
echo "test.sh: $phases"
