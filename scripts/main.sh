#!/usr/bin/env bash
# The main job: set up, then scan every built-in test piece of the paper and print the table
# (piece, points found, coverage, largest gap, over-sampling, aliasing, probes, time). Clouds and the
# table as CSV go to out/pieces/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
"${BUILD_DIR:-build}/bin/csfa" pieces --out out/pieces "$@"
