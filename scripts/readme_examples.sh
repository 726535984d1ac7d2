#!/usr/bin/env bash
# Runs every asmc example of the README's "Using it" block at its full
# budget, in README order, in a scratch folder that links the repository's
# data/ and scenarios/, and prints each one's exit status and wall time.
#   scripts/readme_examples.sh [FOLDER]     (default: a new folder under /tmp)
# The test suite runs the same lines at a reduced budget
# (CliTest.EveryReadmeExampleRuns); this script is the full-size check.
set -uo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
bin="$repo/build/release/cli/asmc"
if [[ ! -x "$bin" ]]; then
  echo "readme_examples.sh: $bin is missing; run scripts/build.sh release asmc asmc_identify first" >&2
  exit 2
fi
work=${1:-$(mktemp -d /tmp/asmc-readme.XXXXXX)}
mkdir -p "$work" && cd "$work" || exit 2
ln -sfn "$repo/data" data
ln -sfn "$repo/scenarios" scenarios
mkdir -p build/release/cli
ln -sfn "$bin" build/release/cli/asmc
ln -sfn "$repo/build/release/cli/libasmc_identify.so" build/release/cli/libasmc_identify.so 2>/dev/null || true
# The asmc lines of the first shell block after "## Using it", continuations joined.
mapfile -t examples < <(awk '
  /^## Using it/ { on = 1; next }
  on && /^```sh/ { inblock = 1; next }
  inblock && /^```/ { exit }
  inblock {
    line = $0
    if (joined == "" && line !~ /^build\/release\/cli\/asmc /) next
    if (line ~ /\\$/) { sub(/\\$/, "", line); joined = joined line; next }
    print joined line; joined = ""
  }' "$repo/README.md")
failed=0
# One example: its status, seconds and line; sets rc.
run_one() {
  local start end
  start=$(date +%s.%N)
  bash -c "$1" </dev/null >/dev/null 2>"$work/last.err"
  rc=$?
  end=$(date +%s.%N)
  printf '%-6s %8.1f  %s\n' "$rc" "$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')" \
    "$(echo "$1" | sed 's/  *#.*//' | tr -s ' ' | cut -c1-150)"
}
printf '%-6s %8s  %s\n' status seconds example
# An example that needs a file a later one writes (simulate --gains before
# the tune that writes gains.json) runs again after the rest.
deferred=()
for ex in "${examples[@]}"; do
  run_one "$ex"
  if [[ $rc -eq 2 ]] && grep -qi "no such" "$work/last.err"; then
    deferred+=("$ex")
  elif [[ $rc -ne 0 ]]; then
    failed=$((failed + 1))
    sed 's/^/         /' "$work/last.err" | head -3
  fi
done
if [[ ${#deferred[@]} -gt 0 ]]; then
  echo "again, now that the files they read exist:"
  for ex in "${deferred[@]}"; do
    run_one "$ex"
    if [[ $rc -ne 0 ]]; then
      failed=$((failed + 1))
      sed 's/^/         /' "$work/last.err" | head -3
    fi
  done
fi
echo "${#examples[@]} examples, $failed failed, in $work"
[[ $failed -eq 0 ]]
