#!/usr/bin/env bash
# The main job, on the embedded default scenario: installs the dependencies,
# builds, then runs the whole chain into one output folder (default output/):
#   1. the paper reproduction (both scenarios, sign and sat switching),
#   2. a tuning job on paper-infinity under the field profile
#      (scenarios/tune/field.yaml: sensor noise, encoders, a one-sample delay,
#      a lagging drive, a torque limit, control periods of 1-5 ms, plants on
#      both sides of the model, load and terrain changes; seed 1) that tunes
#      every control law on the same members and keeps the best (--controller
#      auto; the comparison is in the gain file),
#   3. its validation on 500 fresh members under the same conditions, against
#      the paper's gains with sign and with sat switching (seed 1001),
#   4. a stress search for its worst case, with figures of that member,
#   5. the tuned gains on the paper plant under those conditions, with figures,
#   6. one HTML page of the evidence (output/report.html).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-output}
scripts/install_deps.sh
scripts/build.sh release asmc  # what the job runs: not the tests, the benchmarks or the identify module
asmc=build/release/cli/asmc
start=$(date +%s)

"$asmc" reproduce --out "$out/paper" --quiet
mkdir -p "$out/tuning"
tune_start=$(date +%s)
"$asmc" tune --scenario paper-infinity --config scenarios/tune/field.yaml --controller auto \
  --out "$out/tuning/gains.json" --checkpoint "$out/tuning/checkpoint.json" --seed 1
"$asmc" validate --gains "$out/tuning/gains.json" --ensemble 500 --seed 1001 \
  --baseline scenario --baseline scenario,switching=sat,width=0.05 \
  --out "$out/tuning/validation.json" --markdown "$out/tuning/validation.md"
"$asmc" stress --gains "$out/tuning/gains.json" --out "$out/tuning/stress.json" \
  --markdown "$out/tuning/stress.md" --plot "$out/tuning/worst-case" --quiet
"$asmc" simulate --gains "$out/tuning/gains.json" \
  --metrics "$out/tuning/tuned-run.json" --plot "$out/tuning/tuned-run" --quiet
# The evidence on one page: the gain set, the comparison of laws, the
# validation against the paper's gains, the worst case.
"$asmc" report --gains "$out/tuning/gains.json" --validation "$out/tuning/validation.json" \
  --stress "$out/tuning/stress.json" --out "$out/report.html"
tune_end=$(date +%s)
# The tuned controller as dependency-free C, and the proof that it is the
# simulated one: its replay of a 30 s run, compiled with the system's C compiler.
"$asmc" export --gains "$out/tuning/gains.json" --out "$out/export" --quiet
cc -std=c99 -Wall -Wextra -pedantic -Werror -O2 "$out/export/asmc_replay.c" -lm -o "$out/export/replay"
"$out/export/replay" "$out/export/asmc_replay.csv" >"$out/export/replay.txt"
# The field profile reads the wheels through encoders: the exported speed
# estimate (asmc_controller_step_counts) replayed from the counts alone.
if [ -f "$out/export/asmc_replay_counts.csv" ]; then
  "$out/export/replay" "$out/export/asmc_replay_counts.csv" >"$out/export/replay_counts.txt"
fi
# A short real-time session: the exported controller (examples/hil/) against
# the plant over UDP on loopback.
"$asmc" hil --gains "$out/tuning/gains.json" --duration 5 --out "$out/export/hil.json" \
  --markdown "$out/export/hil.md" --quiet

end=$(date +%s)
echo "main job finished in $(( end - start )) s, the tuning part in $(( tune_end - tune_start )) s" \
  "(install and build aside): everything is in $out/"
echo "  $out/report.html                 the tuning job's evidence on one page (gain set, laws, validation, worst case)"
echo "  $out/paper/summary.md            paper reproduction, figures in $out/paper/*/"
echo "  $out/tuning/gains.json           the recommended law and its gains under the field profile, with the comparison"
echo "  $out/tuning/validation.md        held out: against the paper's gains (sign and sat) on 500 plants"
echo "  $out/tuning/stress.md            the worst case an adversary finds, figures in $out/tuning/worst-case/"
echo "  $out/tuning/tuned-run/           figures of the tuned gains on the paper plant under field conditions"
echo "  $out/export/asmc_controller.h    the tuned controller as C99 (docs/deploy.md); replay: $(cat "$out/export/replay.txt")"
if [ -f "$out/export/replay_counts.txt" ]; then
  echo "                                   from encoder counts: $(cat "$out/export/replay_counts.txt")"
fi
echo "  $out/export/hil.md               5 s of it in real time against the plant over UDP: deadlines, latency, tracking"
