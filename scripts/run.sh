#!/usr/bin/env bash
# The main job: installs the dependencies, builds, and runs the paper
# reproduction on the embedded default scenarios, writing figures and
# metrics into one output folder (default: output/).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-output}
scripts/install_deps.sh
scripts/build.sh release
build/release/cli/asmc reproduce --out "$out/paper"
echo "main job finished: results in $out/"
