#!/usr/bin/env bash
# Runs each libFuzzer harness of the input readers (scenario YAML, --set,
# gain JSON, params.json, checkpoint, CSV) for SECONDS (default 60), from
# the checked-in seed corpus in fuzz/corpus/ (left as it is: new inputs go
# to build/asan/fuzz-corpus/), as many at once as there are cores. A crash
# ends the run once the harnesses beside it finish, with its input saved
# under build/asan/fuzz-crashes/ and a non-zero exit; add that input to
# fuzz/corpus/<harness>/ so every later run replays it. Each harness gets
# a TMPDIR of its own, which must be empty when it ends: a harness that
# leaves its input files behind fails.
#   scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
if ! [[ "$seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "fuzz.sh: SECONDS must be a whole number >= 1 (got '$seconds')" >&2
  exit 2
fi
scripts/build.sh asan
root=$(pwd)
# One harness: its corpus, crashes and log under build/asan/.
fuzz_one() {  # fuzz_one NAME
  local name=$1
  local work="$root/build/asan/fuzz-corpus/$name" crashes="$root/build/asan/fuzz-crashes/$name"
  local log="$root/build/asan/fuzz-$name.log" tmp="$root/build/asan/fuzz-tmp/$name"
  rm -rf "$tmp"
  mkdir -p "$work" "$crashes" "$tmp"
  (cd "$work" && TMPDIR="$tmp" ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$root/build/asan/fuzz/fuzz_$name" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -artifact_prefix="$crashes/" "$work" "$root/fuzz/corpus/$name" >"$log" 2>&1)
}
# The harnesses run side by side, one to a core; each still gets SECONDS.
names=(scenario set gains params checkpoint log_csv)
jobs=$(nproc)
declare -A pid
failed=""
for ((i = 0; i < ${#names[@]}; i += jobs)); do
  for name in "${names[@]:i:jobs}"; do
    fuzz_one "$name" &
    pid[$name]=$!
  done
  for name in "${names[@]:i:jobs}"; do
    wait "${pid[$name]}" || failed+=" $name"
  done
done
for name in "${names[@]}"; do
  log="$root/build/asan/fuzz-$name.log"
  if [[ " $failed " == *" $name "* ]]; then
    echo "fuzz.sh: fuzz_$name crashed; its input is in $root/build/asan/fuzz-crashes/$name/ (log: $log)" >&2
    tail -n 30 "$log" >&2
  elif left=$(find "$root/build/asan/fuzz-tmp/$name" -mindepth 1 | head -n 1) && [[ -n "$left" ]]; then
    echo "fuzz.sh: fuzz_$name left $left behind in its TMPDIR" >&2
    failed+=" $name"
  else
    echo "fuzz_$name: $(grep -m1 -o 'Done [0-9]* runs in [0-9]* second(s)' "$log" || echo 'no summary'), no crash"
  fi
done
[[ -z "$failed" ]]
