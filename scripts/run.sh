#!/usr/bin/env bash
# The main job, on the embedded default scenario: installs the dependencies,
# builds, then runs the whole chain into one output folder (default output/):
#   1. the paper reproduction (both scenarios, sign and sat switching),
#   2. a tuning job on paper-infinity (16 members, 600 evaluations, seed 1),
#   3. its validation against the paper's gains on 500 fresh members (seed 1001),
#   4. the tuned gains on the paper plant, with figures.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-output}
scripts/install_deps.sh
scripts/build.sh release
asmc=build/release/cli/asmc
start=$(date +%s)

"$asmc" reproduce --out "$out/paper" --quiet
mkdir -p "$out/tuning"
"$asmc" tune --scenario paper-infinity --out "$out/tuning/gains.json" \
  --checkpoint "$out/tuning/checkpoint.json" --seed 1
"$asmc" validate --scenario paper-infinity --gains "$out/tuning/gains.json" --baseline scenario \
  --ensemble 500 --seed 1001 --out "$out/tuning/validation.json" --markdown "$out/tuning/validation.md"
"$asmc" simulate --scenario paper-infinity --gains "$out/tuning/gains.json" \
  --metrics "$out/tuning/tuned-run.json" --plot "$out/tuning/tuned-run" --quiet

echo "main job finished in $(( $(date +%s) - start )) s (install and build aside): everything is in $out/"
echo "  $out/paper/summary.md            paper reproduction, figures in $out/paper/*/"
echo "  $out/tuning/gains.json           tuned gain set with its evidence"
echo "  $out/tuning/validation.md        tuned against the paper's gains on 500 held-out plants"
echo "  $out/tuning/tuned-run/           figures of the tuned gains on the paper plant"
