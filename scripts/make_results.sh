#!/usr/bin/env bash
# Regenerates the committed results in results/ from the current build.
#   scripts/make_results.sh            -> everything
#   scripts/make_results.sh paper      -> the paper reproduction
#   scripts/make_results.sh tuning     -> tuned gain sets and their validation
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}
scripts/install_deps.sh
scripts/build.sh release
asmc=build/release/cli/asmc

if [ "$what" = all ] || [ "$what" = paper ]; then
  rm -rf results/paper
  "$asmc" reproduce --out results/paper --quiet
fi

if [ "$what" = all ] || [ "$what" = tuning ]; then
  rm -rf results/tuning
  mkdir -p results/tuning
  # name, scenario, tuning config (empty = defaults)
  jobs=(
    "paper-infinity paper-infinity -"
    "paper-circle paper-circle -"
    "paper-infinity-sign paper-infinity scenarios/tune/sign.yaml"
    "paper-circle-torque-limited paper-circle scenarios/tune/torque-limited.yaml"
  )
  for job in "${jobs[@]}"; do
    read -r name scenario config <<<"$job"
    cfg=()
    [ "$config" != "-" ] && cfg=(--config "$config")
    "$asmc" tune --scenario "$scenario" "${cfg[@]}" --seed 1 --out "results/tuning/$name.gains.json" --quiet
    "$asmc" validate --scenario "$scenario" --gains "results/tuning/$name.gains.json" --baseline scenario \
      --ensemble 500 --seed 1001 --out "results/tuning/$name.validation.json" \
      --markdown "results/tuning/$name.validation.md" --quiet
    "$asmc" simulate --scenario "$scenario" --gains "results/tuning/$name.gains.json" \
      --metrics "results/tuning/$name.run.json" --plot "results/tuning/$name" --quiet
  done
fi
