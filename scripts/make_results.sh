#!/usr/bin/env bash
# Regenerates the committed results in results/ from the current build.
#   scripts/make_results.sh            -> everything
#   scripts/make_results.sh paper      -> the paper reproduction
#   scripts/make_results.sh tuning     -> tuned gain sets and their validation
#   scripts/make_results.sh identification -> Husky logs and a synthetic log with a known truth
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

if [ "$what" = all ] || [ "$what" = identification ]; then
  rm -rf results/identification
  mkdir -p results/identification
  husky=../shared/data/borealtc-husky/FLOORING
  fit="$husky/pro_00.csv $husky/pro_03.csv $husky/pro_04.csv $husky/pro_06.csv"
  held="$husky/pro_05.csv,$husky/pro_07.csv,$husky/pro_09.csv,$husky/pro_01.csv,$husky/pro_02.csv,$husky/pro_08.csv"
  for method in both ee; do
    # shellcheck disable=SC2086
    "$asmc" identify $fit --validate-on "$held" --config scenarios/identify/husky.yaml --method "$method" \
      --out "results/identification/husky-$method.params.json" --plot "results/identification/husky-$method" \
      > "results/identification/husky-$method.txt"
  done

  # A log with a known truth: the paper plant under multisine torques, 60 s at
  # 1 kHz, 4096-count encoders, speed and torque noise; identified, then the
  # estimate and its covariance feed a tuning job and its validation.
  syn=results/identification/synthetic
  "$asmc" simulate --scenario paper-infinity --record-log "$syn.log.csv" --quiet \
    --set record.duration=60 --set record.sample_rate=1000 --set record.encoder_counts=4096 \
    --set record.speed_noise=0.02 --set record.torque_noise=0.1 --set "plant.F_v=[0.5,0.7]" --set "plant.F_s=[1.0,1.3]"
  "$asmc" identify "$syn.log.csv" --holdout 0.25 --out "$syn.params.json" --plot "$syn" > "$syn.txt"
  rm -f "$syn.log.csv"  # 6 MB; the command above makes it again
  "$asmc" tune --scenario paper-infinity --plant "$syn.params.json" --seed 1 --budget 300 \
    --out "$syn.gains.json" --quiet
  "$asmc" validate --scenario paper-infinity --plant "$syn.params.json" --gains "$syn.gains.json" \
    --baseline scenario --ensemble 300 --seed 1001 --out "$syn.validation.json" --markdown "$syn.validation.md" --quiet
fi
