#!/usr/bin/env bash
# Flops and instructions per step, counted, and the fraction of peak they
# reach: what bounds the step, the closed loop and the lock-step batch.
#   scripts/flops.sh [OUT.md]   (default results/benchmarks/flops.md; about a minute)
# This VM gives no hardware counters, so the count comes from Valgrind's
# callgrind (every instruction executed, with its address) and objdump (what
# each address is). A flop is one double-precision add, subtract, multiply,
# divide or square root, in each lane of a vector instruction; a fused
# multiply-add is two. Valgrind runs no AVX-512, so the batch is counted in
# its AVX2 build: the same arithmetic per member as the AVX-512 build
# (docs/simd.md), four doubles to an instruction instead of eight. The speeds and the clock
# are measured on the machine itself, outside Valgrind.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/benchmarks/flops.md}
command -v valgrind >/dev/null || scripts/install_deps.sh --profiling
scripts/build.sh release asmc_bench asmc >/dev/null
bench=build/release/benchmarks/asmc_bench
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Steps of one paper-infinity run: duration / control period.
steps_per_run=$(build/release/cli/asmc scenarios --show paper-infinity |
  awk '/^  duration:/ { d = $2 } /^  control_period:/ { t = $2 } END { printf "%d", d / t + 0.5 }')

# profile NAME FILTER FUNCTION PATTERN: callgrind over FUNCTION (and what
# it calls; PATTERN is its whole name, so that no lambda inside it matches
# and toggles the collection off) while asmc_bench runs FILTER; prints the
# number of calls of FUNCTION.
profile() {
  valgrind --tool=callgrind --dump-instr=yes --compress-pos=no --compress-strings=no --collect-atstart=no \
    "--toggle-collect=$4" --callgrind-out-file="$work/$1.out" \
    "$bench" --benchmark_filter="$2" --benchmark_min_time=0 >/dev/null 2>"$work/$1.err"
  awk -v fn="$3(" 'index($0, "cfn=" fn) == 1 { want = 1; next } want && /^calls=/ { split($1, c, "="); n += c[2] } { want = 0 }
    END { print n + 0 }' "$work/$1.out"
}

# count NAME STEPS: instructions and flops per step of a profile.
count() {
  local prof=$work/$1.out
  # Executions per (object, address); a cost line after calls= is the
  # call's inclusive cost, not an instruction's.
  awk '/^ob=/ { ob = substr($0, 4); next } /^calls=/ { skip = 1; next }
       /^0x[0-9a-f]+ [0-9]+ [0-9]+/ { if (skip) { skip = 0; next } n[ob " " $1] += $3; next } { skip = 0 }
       END { for (k in n) print k, n[k] }' "$prof" >"$work/$1.counts"
  : >"$work/$1.insns"
  for ob in $(cut -d' ' -f1 "$work/$1.counts" | sort -u); do
    objdump -d --no-show-raw-insn "$ob" |
      awk -v ob="$ob" 'match($0, /^ *[0-9a-f]+:\t/) { a = $1; sub(/:$/, "", a); sub(/^0+/, "", a)
        line = substr($0, RLENGTH + 1); split(line, f, /[ \t]+/); print ob, "0x" a, f[1], line }' >>"$work/$1.insns"
  done
  awk -v steps="$2" '
    FNR == NR { n[$1 " " $2] = $3; next }
    ($1 " " $2) in n {
      k = n[$1 " " $2]; mn = $3; all += k
      if (mn !~ /^v?(add|sub|mul|div|sqrt)(pd|sd)$/ && mn !~ /^vfn?m(add|sub)(132|213|231)(pd|sd)$/) next
      w = mn ~ /sd$/ ? 1 : ($0 ~ /%zmm/ ? 8 : ($0 ~ /%ymm/ ? 4 : 2))
      if (mn ~ /^vf/) { w *= 2; kind = "fma" } else { kind = mn; sub(/^v/, "", kind); sub(/(pd|sd)$/, "", kind) }
      fl[kind] += k * w; total += k * w; fp += k
    }
    END {
      printf "%.0f %.0f %.0f", all / steps, fp / steps, total / steps
      split("add sub mul div sqrt fma", order, " ")
      for (i = 1; i <= 6; ++i) printf " %s=%.1f", order[i], fl[order[i]] / steps
      printf "\n"
    }' "$work/$1.counts" "$work/$1.insns"
}

calls=$(profile step 'BM_AsmcControlStep/sat$' 'asmc::Controller::Step' 'asmc::Controller::Step(*) const')
step=$(count step "$calls")
calls=$(profile loop 'BM_ClosedLoopPaperInfinity' 'asmc::Simulate' 'asmc::Simulate(*)')
loop=$(count loop "$((calls * steps_per_run))")
calls=$(profile batch 'BM_EnsembleIsa/avx2/16/1' 'asmc::batch::RunLanesAvx2' 'asmc::batch::RunLanesAvx2(*)')
batch=$(count batch "$((calls * 16 * steps_per_run))")

# The clock: a chain of dependent integer adds runs one a cycle.
cat >"$work/clock.cc" <<'EOF'
#include <chrono>
#include <cstdio>
int main() {
  double best = 0.0;
  for (int rep = 0; rep < 5; ++rep) {
    unsigned long x = 1;
    const unsigned long n = 200000000UL;
    const auto t0 = std::chrono::steady_clock::now();
    for (unsigned long i = 0; i < n; ++i)
      asm volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0" : "+r"(x));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (4.0 * n / s > best) best = 4.0 * n / s;
  }
  std::printf("%.3g\n", best / 1e9);
}
EOF
g++ -O2 "$work/clock.cc" -o "$work/clock"
ghz=$("$work/clock")

# The speeds, outside Valgrind: medians of 5.
"$bench" --benchmark_filter='BM_AsmcControlStep/sat$|BM_ClosedLoopPaperInfinity|BM_EnsembleIsa/(avx2|avx512)/16/1' \
  --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_min_time=0.3 \
  --benchmark_format=json 2>/dev/null >"$work/speed.json"
speed() {  # NAME -> seconds per iteration (median)
  awk -v want="$1_median" '
    /"name":/ { n = $2; gsub(/[",]/, "", n) }
    /"real_time":/ { t = $2; gsub(/,/, "", t) }
    /"time_unit":/ { u = $2; gsub(/[",]/, "", u); if (n == want) { s = u == "ns" ? 1e-9 : u == "us" ? 1e-6 : u == "ms" ? 1e-3 : 1; printf "%.6g\n", t * s } }' \
    "$work/speed.json"
}
t_step=$(speed 'BM_AsmcControlStep/sat')
t_loop=$(speed 'BM_ClosedLoopPaperInfinity')
t_avx2=$(speed 'BM_EnsembleIsa/avx2/16/1/real_time')
t_avx512=$(speed 'BM_EnsembleIsa/avx512/16/1/real_time')

awk -v ghz="$ghz" -v spr="$steps_per_run" -v step="$step" -v loop="$loop" -v batch="$batch" \
  -v t_step="$t_step" -v t_loop="$t_loop" -v t_avx2="$t_avx2" -v t_avx512="$t_avx512" \
  -v cpu="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')" -v cores="$(nproc)" '
  function row(what, counted, secs_per_step, lanes,   c, rate, gflops, peak) {
    split(counted, c, " ")
    rate = 1 / secs_per_step
    gflops = c[3] * rate / 1e9
    peak = ghz * 4 * lanes  # per core: 2 multiply and 2 add pipes, each `lanes` doubles wide
    printf "| %s | %d | %d | %d | %s | %.3g M | %.2f | %.0f %% of %.1f (%s) |\n", what, c[1], c[2], c[3],
      c[4] " " c[5] " " c[6] " " c[7] " " c[8] " " c[9], rate / 1e6, gflops, 100 * gflops / peak, peak,
      lanes == 1 ? "scalar" : lanes == 4 ? "256-bit vectors" : "512-bit vectors"
  }
  BEGIN {
    printf "Flops and instructions per step, counted by `scripts/flops.sh` (Valgrind callgrind and objdump);\n"
    printf "speeds from asmc_bench (medians of 5, outside Valgrind); %s, %d cores, clock %.3g GHz\n", cpu, cores, ghz
    printf "(a chain of dependent adds, one a cycle). Peak per core, double precision, without fused\n"
    printf "multiply-adds: 4 scalar flops a cycle (two multiply and two add pipes), 16 in 256-bit vectors,\n"
    printf "32 in 512-bit vectors, which this core (CPU family 26, AMD Zen 5) runs at full width: the\n"
    printf "AVX-512 build took 12.3 ms for 16 members in 8-double vectors, against 21.7 ms in 4-double\n"
    printf "ones (docs/simd.md). No fused multiply-add is generated (-ffp-contract=off): the FMA flops\n"
    printf "are glibc'"'"'s sincos.\n\n"
    printf "| what (per step) | instructions | FP instructions | flops | by kind | steps/s | GFLOP/s | of peak [GFLOP/s] |\n"
    printf "|---|---|---|---|---|---|---|---|\n"
    row("ASMC control step, sat (BM_AsmcControlStep/sat)", step, t_step, 1)
    row("closed loop, one member (BM_ClosedLoopPaperInfinity, " spr " steps)", loop, t_loop / spr, 1)
    row("lock-step batch, AVX2, per member-step (BM_EnsembleIsa/avx2)", batch, t_avx2 / (16 * spr), 4)
    split(batch, b, " ")
    rate = 16 * spr / t_avx512
    printf "| lock-step batch, AVX-512 (BM_EnsembleIsa/avx512, the same flops), per member-step | - | - | %d | - | %.3g M | %.2f | %.0f %% of %.1f (512-bit vectors) |\n",
      b[3], rate / 1e6, b[3] * rate / 1e9, 100 * b[3] * rate / 1e9 / (32 * ghz), 32 * ghz
    printf "\nTargets of issue 13, as flops at this clock: 50 M member-steps/s on one core is %.1f GFLOP/s,\n", 50e6 * b[3] / 1e9
    printf "%.0f %% of the 512-bit peak; 10 M closed-loop steps/s is %.1f GFLOP/s, %.0f %% of the scalar peak.\n",
      100 * 50e6 * b[3] / 1e9 / (32 * ghz), 10e6 * (split(loop, l, " ") ? l[3] : 0) / 1e9, 100 * 10e6 * l[3] / 1e9 / (4 * ghz)
    split(step, s, " ")
    printf "A 20 ns control step is %.0f cycles for its %d instructions: %.1f a cycle.\n", 20e-9 * ghz * 1e9, s[1], s[1] / (20e-9 * ghz * 1e9)
  }' >"$work/table.md"
mkdir -p "$(dirname "$out")"
mv "$work/table.md" "$out"
echo "flops.sh: wrote $out"
