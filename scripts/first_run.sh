#!/usr/bin/env bash
# The README's two commands from a fresh clone of this repository's HEAD,
# timed: scripts/run.sh (install, build asmc, the main job) and
# scripts/test.sh (install, build, every test). The packages are those
# already on the machine (install_deps.sh then only checks them). Writes
# results/benchmarks/first-run.md (or $1). About 15 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/benchmarks/first-run.md}
rev=$(git rev-parse --short=12 HEAD)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
git clone -q . "$work/asmc"
cd "$work/asmc"
seconds() { local s e; s=$(date +%s.%N); "$@" >"$work/log" 2>&1; e=$(date +%s.%N); echo "$e - $s" | bc -l; }
run=$(seconds scripts/run.sh "$work/output")
job=$(grep -o 'main job finished in [0-9]* s' "$work/log" | grep -o '[0-9]*' | head -1)
rm -rf build
test=$(seconds scripts/test.sh)
cd - >/dev/null
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
{
  echo "# The two README commands from a fresh clone"
  echo
  echo "Made by \`scripts/first_run.sh\` at $rev on $cpu, $(nproc) cores, with the packages already installed"
  echo "(install_deps.sh then only checks them; on a bare Debian 12 their installation adds about a minute)."
  echo
  echo "| command | wall time | of which |"
  echo "|---|---|---|"
  printf '| `scripts/run.sh` | %.0f s | the main job itself %s s; the rest is configuring and building asmc |\n' "$run" "$job"
  printf '| `scripts/test.sh` | %.0f s | release build and every test, the ASan/UBSan build and its tests, fuzzing |\n' "$test"
} >"$out"
cat "$out"
