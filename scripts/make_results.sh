#!/usr/bin/env bash
# Regenerates the committed results in results/ from the current build.
#   scripts/make_results.sh            -> everything
#   scripts/make_results.sh paper      -> the paper reproduction
#   scripts/make_results.sh tuning     -> the field-robust sets (recommended law) and their validation
#   scripts/make_results.sh ideal      -> the ideal-simulation sets (no noise, delay or limit)
#   scripts/make_results.sh identification -> Husky logs and a synthetic log with a known truth
#   scripts/make_results.sh controllers -> every law tuned and compared under the field profile, and the map
#                                          of where adaptation pays
#   scripts/make_results.sh contact    -> every law's set on the MuJoCo engine: tyre friction, ice, slope, bumps,
#                                         pose from odometry; the sim-to-sim table; tuning for odometry
#                                         (CONTACT_MEMBERS=N members per cell, default 200)
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}
scripts/install_deps.sh
scripts/build.sh release
asmc=build/release/cli/asmc
# Transcripts without the periodic progress lines, the same on every run.
export ASMC_PROGRESS_EVERY=0

if [ "$what" = all ] || [ "$what" = paper ]; then
  rm -rf results/paper
  "$asmc" reproduce --out results/paper --quiet
fi

if [ "$what" = all ] || [ "$what" = tuning ]; then
  find results/tuning -mindepth 1 -maxdepth 1 ! -name ideal -exec rm -rf {} +
  mkdir -p results/tuning
  # Field-robust sets: the recommended law and its gains under the field
  # profile (every law tuned, the lowest objective written, with the
  # comparison), validated on 500 held-out members under the same conditions
  # against the paper's gains with sign and with sat(0.05), again at
  # Ts = 10 ms, stressed, and a trade-off front of the recommended law
  # between tail error and chattering.
  for name in infinity circle; do
    g=results/tuning/field-$name.gains.json
    "$asmc" tune --scenario "paper-$name" --config scenarios/tune/field.yaml --controller auto --seed 1 --out "$g" \
      --quiet
    law=$(grep -m1 '"controller_type"' "$g" | sed 's/.*: *"\([^"]*\)".*/\1/')
    "$asmc" validate --gains "$g" --ensemble 500 --seed 1001 \
      --baseline scenario --baseline scenario,switching=sat,width=0.05 \
      --out "results/tuning/field-$name.validation.json" --markdown "results/tuning/field-$name.validation.md" --quiet
    "$asmc" validate --gains "$g" --ensemble 500 --seed 1001 \
      --set simulation.control_period=0.01 --set ensemble.control_period=none \
      --baseline scenario --baseline scenario,switching=sat,width=0.05 \
      --out "results/tuning/field-$name.ts10ms.json" --markdown "results/tuning/field-$name.ts10ms.md" --quiet
    "$asmc" stress --gains "$g" --out "results/tuning/field-$name.stress.json" \
      --markdown "results/tuning/field-$name.stress.md" --plot "results/tuning/field-$name-worst" --quiet
    "$asmc" simulate --gains "$g" --metrics "results/tuning/field-$name.run.json" \
      --plot "results/tuning/field-$name" --quiet
    "$asmc" tune --scenario "paper-$name" --config scenarios/tune/field.yaml --controller "$law" --seed 1 \
      --budget 800 --pareto tail_rms,chattering --pareto-points 5 --out "results/tuning/field-$name-front.gains.json" \
      --quiet
  done

fi

if [ "$what" = all ] || [ "$what" = ideal ]; then
  rm -rf results/tuning/ideal
  mkdir -p results/tuning/ideal
  # Ideal-simulation sets: no sensor noise, no delay, no torque limit, a
  # fixed 1 ms period, plants no lighter than the model. Kept to show what
  # the ideal loop rewards; not for a robot.
  # name, scenario, tuning config
  jobs=(
    "paper-infinity paper-infinity scenarios/tune/ideal.yaml"
    "paper-circle paper-circle scenarios/tune/ideal.yaml"
    "paper-infinity-sign paper-infinity scenarios/tune/sign.yaml"
    "paper-circle-torque-limited paper-circle scenarios/tune/torque-limited.yaml"
  )
  for job in "${jobs[@]}"; do
    read -r name scenario config <<<"$job"
    cfg=()
    [ "$config" != "-" ] && cfg=(--config "$config")
    g=results/tuning/ideal/$name.gains.json
    "$asmc" tune --scenario "$scenario" "${cfg[@]}" --seed 1 --out "$g" --quiet
    "$asmc" validate --gains "$g" --baseline scenario --ensemble 500 --seed 1001 \
      --out "results/tuning/ideal/$name.validation.json" --markdown "results/tuning/ideal/$name.validation.md" --quiet
    "$asmc" simulate --gains "$g" --metrics "results/tuning/ideal/$name.run.json" --plot "results/tuning/ideal/$name" \
      --quiet
  done
fi

if [ "$what" = all ] || [ "$what" = identification ]; then
  rm -rf results/identification
  mkdir -p results/identification
  husky=data/borealtc-husky/FLOORING
  fit="$husky/pro_00.csv $husky/pro_03.csv $husky/pro_04.csv $husky/pro_06.csv"
  held="$husky/pro_05.csv,$husky/pro_07.csv,$husky/pro_09.csv,$husky/pro_01.csv,$husky/pro_02.csv,$husky/pro_08.csv"
  for method in both ee; do
    # shellcheck disable=SC2086
    "$asmc" identify $fit --validate-on "$held" --config scenarios/identify/husky.yaml --method "$method" \
      --out "results/identification/husky-$method.params.json" --plot "results/identification/husky-$method" \
      > "results/identification/husky-$method.txt"
  done
  # The same fitted on the 10-step-ahead prediction error, scored at 1 to 30 steps.
  # shellcheck disable=SC2086
  "$asmc" identify $fit --validate-on "$held" --config scenarios/identify/husky.yaml --method pe --horizon 10 \
    --horizons 1,3,10,30 --out results/identification/husky-pe.params.json > results/identification/husky-pe.txt
  # The same with the skid-steer turning resistance freed.
  # shellcheck disable=SC2086
  "$asmc" identify $fit --validate-on "$held" --config scenarios/identify/husky.yaml --free F_turn \
    --out results/identification/husky-turn.params.json --plot results/identification/husky-turn \
    > results/identification/husky-turn.txt

  # The README's chain for the Husky (docs/identification.md, "The Husky, from
  # logs to a gain set"): the equation-error fit with the yaw inertia from the
  # datasheet, a gain set tuned for the robot's own limits, its validation on
  # 500 fresh members; and the same tuning on the default fit, which names the
  # range that keeps its set from passing.
  chain=results/identification/husky-chain
  mkdir -p "$chain"
  # shellcheck disable=SC2086
  "$asmc" identify $fit --config scenarios/identify/husky.yaml --validate-on "$husky/pro_05.csv" --method ee \
    --fix H_diff=2.3 --out "$chain/husky-ee.json" > "$chain/identify.txt"
  "$asmc" tune --plant "$chain/husky-ee.json" --config scenarios/tune/robot.yaml --out "$chain/husky-gains.json" \
    > "$chain/tune.txt" 2>&1
  "$asmc" validate --gains "$chain/husky-gains.json" --ensemble 500 --seed 1001 --out "$chain/validation.json" \
    --markdown "$chain/validation.md" > "$chain/validate.txt" 2>&1
  "$asmc" tune --plant results/identification/husky-both.params.json --config scenarios/tune/robot.yaml \
    --out "$chain/default-fit.gains.json" > "$chain/default-fit.tune.txt" 2>&1

  # Held-out prediction, each FLOORING run left out in turn, per method.
  /usr/bin/python3 scripts/husky_lolo.py "$asmc" results/identification/husky-lolo.md
  # The k-step fit against a SciPy least-squares fit of the same model, each run left out in turn.
  /usr/bin/python3 scripts/husky_scipy_pe.py "$asmc" results/identification/husky-scipy.md

  # A log with a known truth: the paper plant under multisine torques, 60 s at
  # 1 kHz, 4096-count encoders, speed and torque noise; identified, then the
  # estimate and its covariance feed a tuning job and its validation.
  syn=results/identification/synthetic
  "$asmc" simulate --scenario paper-infinity --record-log "$syn.log.csv" --quiet \
    --set record.duration=60 --set record.sample_rate=1000 --set record.encoder_counts=4096 \
    --set record.speed_noise=0.02 --set record.torque_noise=0.1 --set "plant.F_v=[0.5,0.7]" --set "plant.F_s=[1.0,1.3]"
  "$asmc" identify "$syn.log.csv" --holdout 0.25 --out "$syn.params.json" --plot "$syn" > "$syn.txt"
  rm -f "$syn.log.csv"  # 6 MB; the command above makes it again
  # From the log to a robust tuning problem (docs/identification.md): the
  # estimate's Gaussian widened 5x, tuned under the first edition of the
  # field profile, validated on 300 fresh members under the conditions the
  # gain file records.
  "$asmc" tune --scenario paper-infinity --plant "$syn.params.json" --inflate 5 --config scenarios/tune/field-v1.yaml \
    --seed 1 --out "$syn.gains.json" --quiet
  "$asmc" validate --gains "$syn.gains.json" --plant "$syn.params.json" --inflate 5 \
    --baseline scenario --baseline scenario,switching=sat,width=0.05 --ensemble 300 --seed 1001 \
    --out "$syn.validation.json" --markdown "$syn.validation.md" --quiet
fi

if [ "$what" = all ] || [ "$what" = controllers ]; then
  rm -rf results/controllers
  mkdir -p results/controllers
  # The benchmark of the laws under the field profile: every law tuned on
  # the same 32 members (tune --controller auto, seed 1; each adaptive law
  # also from its fixed-gain law's optimum), then all six scored on the same
  # 500 held-out members (seed 1001) with per-member distributions, a run of
  # the recommended set, and the map of where adaptation pays: the laws as
  # tuned, and tuned again in each cell, over event size and noise level.
  for name in infinity circle; do
    g=results/controllers/$name.gains.json
    "$asmc" tune --scenario "paper-$name" --config scenarios/tune/field.yaml --controller auto --seed 1 --out "$g" \
      --quiet
    baselines=()
    for law in smc super-twisting asmc asmc-filtered asmc-equivalent adaptive-super-twisting; do
      baselines+=(--baseline "$g,candidate=$law")
    done
    "$asmc" validate --gains "$g" --ensemble 500 --seed 1001 "${baselines[@]}" \
      --out "results/controllers/$name.validation.json" --markdown "results/controllers/$name.validation.md" \
      --plot "results/controllers/$name-distributions" --quiet
    "$asmc" simulate --gains "$g" --metrics "results/controllers/$name.run.json" --plot "results/controllers/$name" \
      --quiet
    "$asmc" adaptation-map --gains "$g" --ensemble 100 --seed 1001 --out "results/controllers/$name.map.json" \
      --markdown "results/controllers/$name.map.md" --plot "results/controllers/$name-map" --quiet
    "$asmc" adaptation-map --gains "$g" --ensemble 64 --seed 1001 --retune scenarios/tune/field.yaml --budget 400 \
      --out "results/controllers/$name.map-retuned.json" --markdown "results/controllers/$name.map-retuned.md" \
      --plot "results/controllers/$name-map-retuned" --quiet
  done
fi

if [ "$what" = all ] || [ "$what" = contact ]; then
  # Every law's field-tuned set from results/controllers/ on the MuJoCo
  # engine (docs/contact.md), on the same members (seed 1001) under the
  # conditions it was tuned for, without the long-horizon check: the
  # nominal contact, tyre friction down to 0.1, an ice patch on the
  # lemniscate's left lobe (crossed in the last third), a 5 degree slope and
  # 3 mm cables every 0.5 m, each with the pose from the truth and from
  # odometry. Then the same members on the reduced engine (the sim-to-sim
  # table), and a set tuned for odometry against the field set.
  members=${CONTACT_MEMBERS:-200}
  out=results/contact
  rm -rf "$out"
  mkdir -p "$out"
  g=results/controllers/infinity.gains.json
  # The file's recommended set first, then every other law of its comparison.
  recommended=$(grep -m1 '"controller_type"' "$g" | sed 's/.*: *"\([^"]*\)".*/\1/')
  laws=()
  for law in smc super-twisting asmc asmc-filtered asmc-equivalent adaptive-super-twisting; do
    [ "$law" = "$recommended" ] || laws+=(--baseline "$g,candidate=$law")
  done
  cells=(
    "nominal"
    "mu0.5 plant.contact.tyre_friction=[0.5,0.5]"
    "mu0.3 plant.contact.tyre_friction=[0.3,0.3]"
    "mu0.1 plant.contact.tyre_friction=[0.1,0.1]"
    "ice terrain.patches=[[-1.7,-1.2,-0.5,0.5,0.05]]"
    "slope terrain.slope=5"
    "bumps terrain.bumps.height=0.003 terrain.bumps.spacing=0.5 terrain.bumps.from=-1.5 terrain.bumps.to=1.5"
  )
  for cell in "${cells[@]}"; do
    read -r name keys <<<"$cell"
    sets=()
    for k in $keys; do sets+=(--set "$k"); done
    for pose in truth odometry; do
      "$asmc" validate --gains "$g" "${laws[@]}" --ensemble "$members" --seed 1001 --long-horizon 0 \
        --engine mujoco --set "simulation.pose=$pose" ${sets[@]+"${sets[@]}"} \
        --out "$out/$name-$pose.json" --markdown "$out/$name-$pose.md" --quiet
    done
  done
  for pose in truth odometry; do
    "$asmc" validate --gains "$g" "${laws[@]}" --ensemble "$members" --seed 1001 --long-horizon 0 \
      --engine reduced --set "simulation.pose=$pose" --out "$out/reduced-$pose.json" \
      --markdown "$out/reduced-$pose.md" --quiet
  done
  # Tuning for odometry (scenarios/tune/odometry.yaml: the traction limit),
  # validated with the field set beside it on both engines and both poses;
  # the truth pose with the field profile's localisation noise.
  o=$out/odometry.gains.json
  "$asmc" tune --scenario paper-infinity --config scenarios/tune/odometry.yaml --controller adaptive-super-twisting \
    --seed 1 --out "$o" --quiet
  for engine in reduced mujoco; do
    for pose in truth odometry; do
      noise=()
      [ "$pose" = truth ] && noise=(--set simulation.noise.position=0.002 --set simulation.noise.heading=0.003)
      "$asmc" validate --gains "$o" --baseline "$g" --ensemble "$members" --seed 1001 --long-horizon 0 \
        --engine "$engine" --set "simulation.pose=$pose" "${noise[@]}" \
        --out "$out/tuned-$engine-$pose.json" --markdown "$out/tuned-$engine-$pose.md" --quiet
    done
  done
  for pose in truth odometry; do
    "$asmc" simulate --gains "$g" --engine mujoco --set "simulation.pose=$pose" \
      --set "terrain.patches=[[-1.7,-1.2,-0.5,0.5,0.05]]" --metrics "$out/ice-$pose.run.json" \
      --plot "$out/ice-$pose" --quiet
  done
  python3 scripts/contact_summary.py "$out" "$members"
fi
