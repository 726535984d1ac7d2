#!/usr/bin/env bash
# Benchmarks of an earlier revision beside the work tree's, on the same
# machine, interleaved (old, new, old, new, ...) so that load on a shared
# machine falls on both alike; the median of the runs of each.
#   scripts/bench_compare.sh REV [FILTER] [RUNS] [OUT.md]
# REV is built in a git worktree under ${TMPDIR:-/tmp}; FILTER is a Google
# Benchmark regex (default: all); RUNS defaults to 5; the Markdown table goes
# to OUT.md (default: standard output). ASMC_BENCH_CPU=N runs every binary
# on CPU N alone (taskset): on a VM whose vCPUs differ in speed, a run that
# lands on the slower one would otherwise pick the side it falls on.
# ASMC_BENCH_SAME=1 runs REV's binary on both sides: the "change" column is
# then the noise of the comparison itself, the band a real change must
# leave before it counts.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ $# -lt 1 ]]; then
  echo "usage: scripts/bench_compare.sh REV [FILTER] [RUNS] [OUT.md]" >&2
  exit 2
fi
rev=$1
filter=${2:-.}
runs=${3:-5}
out=${4:-}
if ! [[ "$runs" =~ ^[1-9][0-9]*$ ]]; then
  echo "bench_compare.sh: RUNS must be a whole number >= 1 (got '$runs')" >&2
  exit 2
fi
pin=()
if [[ -n "${ASMC_BENCH_CPU:-}" ]]; then
  if ! [[ "$ASMC_BENCH_CPU" =~ ^[0-9]+$ ]] || ((ASMC_BENCH_CPU >= $(nproc))); then
    echo "bench_compare.sh: ASMC_BENCH_CPU must be a CPU number in [0, $(($(nproc) - 1))] (got '$ASMC_BENCH_CPU')" >&2
    exit 2
  fi
  pin=(taskset -c "$ASMC_BENCH_CPU")
fi
source scripts/old_tree.sh
old_tree_build bench_compare.sh "$rev" asmc_bench benchmarks/asmc_bench
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for ((i = 1; i <= runs; ++i)); do
  for side in old new; do
    bin=build/release/benchmarks/asmc_bench
    [[ $side == old || -n "${ASMC_BENCH_SAME:-}" ]] && bin=$old_tree/build/benchmarks/asmc_bench
    "${pin[@]}" "$bin" --benchmark_filter="$filter" --benchmark_min_time=0.5 \
      --benchmark_out="$work/$side.$i.json" --benchmark_out_format=json >/dev/null 2>&1
  done
done
# Every row of every run: side, name, time in ns (Google Benchmark's JSON
# writes one field to a line: name first, time_unit after real_time).
for f in "$work"/*.json; do
  side=$(basename "$f" | cut -d. -f1)
  awk -v side="$side" '
    function value(line) { sub(/^[^:]*: */, "", line); sub(/,$/, "", line); gsub(/"/, "", line); return line }
    /^ *"name": / { name = value($0) }
    /^ *"real_time": / { t = value($0) }
    /^ *"time_unit": / {
      u = value($0)
      s = u == "ns" ? 1 : u == "us" ? 1e3 : u == "ms" ? 1e6 : 1e9
      printf "%s %s %.6g\n", side, name, t * s
    }' "$f"
done > "$work/rows"
newside="work tree"
[[ -n "${ASMC_BENCH_SAME:-}" ]] && newside="${sha:0:12} again"
table=$(awk -v rev="${sha:0:12}" -v runs="$runs" -v newside="$newside" '
  function median(list,   n, a, i, j, t) {
    n = split(list, a, " ")
    for (i = 1; i <= n; ++i) for (j = i + 1; j <= n; ++j) if (a[j] + 0 < a[i] + 0) { t = a[i]; a[i] = a[j]; a[j] = t }
    return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
  }
  function show(ns) {
    if (ns == "") return "-"
    if (ns >= 1e9) return sprintf("%.3g s", ns / 1e9)
    if (ns >= 1e6) return sprintf("%.3g ms", ns / 1e6)
    if (ns >= 1e3) return sprintf("%.3g us", ns / 1e3)
    return sprintf("%.3g ns", ns)
  }
  { key = $2; if (!(key in seen)) { seen[key] = 1; order[++n] = key }; v[$1, key] = v[$1, key] " " $3 }
  END {
    printf "| benchmark | %s (median of %d) | %s (median of %d) | change |\n|---|---|---|---|\n", rev, runs, newside, runs
    for (k = 1; k <= n; ++k) {
      key = order[k]
      o = ((("old", key) in v) ? median(v["old", key]) : "")
      w = ((("new", key) in v) ? median(v["new", key]) : "")
      change = (o != "" && w != "") ? sprintf("%+.0f %%", 100 * (w / o - 1)) : "-"
      printf "| %s | %s | %s | %s |\n", key, show(o), show(w), change
    }
  }' "$work/rows")
{
  echo "Benchmarks of ${sha:0:12} and of the $newside, interleaved, $runs runs each"
  echo "(\`${ASMC_BENCH_SAME:+ASMC_BENCH_SAME=1 }${ASMC_BENCH_CPU:+ASMC_BENCH_CPU=$ASMC_BENCH_CPU }scripts/bench_compare.sh $rev '$filter' $runs\`); real time per iteration;"
  echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores."
  echo
  echo "$table"
} > "$work/table.md"
if [[ -n "$out" ]]; then
  mkdir -p "$(dirname "$out")"
  cp "$work/table.md" "$out.tmp" && mv "$out.tmp" "$out"
  echo "comparison written to $out"
else
  cat "$work/table.md"
fi
