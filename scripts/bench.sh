#!/usr/bin/env bash
# Runs the benchmarks (5 repetitions, medians; the whole jobs 3) and writes their JSON output,
# a summary table and the machine they ran on into results/benchmarks/.
#   scripts/bench.sh [OUTDIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/benchmarks}
scripts/install_deps.sh
scripts/build.sh release
mkdir -p "$out"
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
  echo "cores: $(nproc)"
  echo "compiler: $(c++ --version | head -1)"
  echo "build type: $(grep -m1 '^CMAKE_BUILD_TYPE' build/release/CMakeCache.txt | cut -d= -f2)"
  echo "flags: $(grep -m1 '^CMAKE_CXX_FLAGS_RELEASE' build/release/CMakeCache.txt | cut -d= -f2) -std=c++20 -ffp-contract=off -fno-math-errno (core); lock-step batch: built for avx512 (16 lanes), avx2 and the SSE2 baseline (8), picked at run time (docs/simd.md); no -march=native"
  echo "benchmark library: $(dpkg-query -W -f='${Version}' libbenchmark-dev 2>/dev/null)"
} > "$out/machine.txt"
build/release/benchmarks/asmc_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_min_time=0.5 --benchmark_out="$out/asmc_bench.json" --benchmark_out_format=json \
  --summary="$out/summary.md"
# Whole jobs: 3 repetitions (a repetition of identify with the spread takes about 8 s).
build/release/benchmarks/asmc_job_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/asmc_job_bench.json" --benchmark_out_format=json
echo "benchmarks written to $out/ (asmc_bench.json, asmc_job_bench.json, summary.md, machine.txt)"
