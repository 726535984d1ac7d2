#!/usr/bin/env bash
# The installed package in use: installs the build into a scratch prefix,
# builds examples/consumer/ against it with find_package(asmc) (a project
# with a core/ folder of its own), runs its two programs and checks their
# figures against asmc's own: the paper circle through asmc::core against
# `asmc simulate --scenario paper-circle`, and a validate job through
# asmc::app against `asmc validate` on the same gain file, members and seed.
#   tests/package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "${1:?usage: package_test.sh BUILD_DIR SOURCE_DIR}" && pwd)
src=$(cd "${2:?usage: package_test.sh BUILD_DIR SOURCE_DIR}" && pwd)
scratch=$(mktemp -d "${TMPDIR:-/tmp}/asmc-package.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
fail() { echo "package_test: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$scratch/prefix" >"$scratch/install.log" 2>&1 ||
  { tail -n 20 "$scratch/install.log" >&2; fail "cmake --install failed"; }
[[ -f "$scratch/prefix/include/asmc/core/scenario.h" ]] || fail "no include/asmc/core/scenario.h in the prefix"
if grep -rEl '#include "(core|tuning|identification|deploy|cluster|app)/' "$scratch/prefix/include/asmc" >/dev/null; then
  fail "installed headers include asmc's folders without asmc/: $(grep -rEl '#include "(core|app)/' "$scratch/prefix/include/asmc" | head -n 3)"
fi
cmake -S "$src/examples/consumer" -B "$scratch/consumer" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$scratch/configure.log" 2>&1 ||
  { tail -n 30 "$scratch/configure.log" >&2; fail "the consumer does not configure with find_package(asmc)"; }
cmake --build "$scratch/consumer" -j "$(nproc)" >"$scratch/build.log" 2>&1 ||
  { grep -m 5 -E 'error|Error' "$scratch/build.log" >&2; fail "the consumer does not build against the package"; }

asmc="$build/cli/asmc"
"$scratch/consumer/simulate" circle >"$scratch/simulate.txt"
"$asmc" simulate --scenario paper-circle --metrics "$scratch/m.json" -q
gains="$src/results/controllers/infinity.gains.json"
"$scratch/consumer/validate" "$gains" 8 1001 >"$scratch/validate.txt"
"$asmc" validate --gains "$gains" --ensemble 8 --seed 1001 --out "$scratch/v.json" -q
python3 - "$scratch" <<'PY'
import json, sys
d = sys.argv[1]
def figures(path):
    return {k: float(v) for k, v in (line.split() for line in open(path))}
sim, m = figures(f"{d}/simulate.txt"), json.load(open(f"{d}/m.json"))["metrics"]
val, v = figures(f"{d}/validate.txt"), json.load(open(f"{d}/v.json"))["gains"]
checks = [("simulate tail_rms", sim["tail_rms"], m["tail_rms"]),
          ("simulate torque_peak", sim["torque_peak"], m["torque_peak"]),
          ("validate objective", val["objective"], v["objective"]["value"]),
          ("validate failures", val["failures"], v["failures"])]
bad = [f"{name}: consumer {a!r}, asmc {b!r}" for name, a, b in checks if a != b]
if bad:
    sys.exit("package_test: the consumer's figures differ from asmc's: " + "; ".join(bad))
print("package_test: the installed package builds a consumer; its figures equal asmc's:",
      ", ".join(f"{name} {a:.6g}" for name, a, _ in checks))
PY
