#!/usr/bin/env bash
# Regenerates the committed results in results/ from the current build.
#   scripts/make_results.sh            -> everything
#   scripts/make_results.sh paper      -> only the paper reproduction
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
