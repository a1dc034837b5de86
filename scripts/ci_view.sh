#!/usr/bin/env bash
# CI after scripts/test.sh: installs Chromium (only here), runs the `csfa view` browser test so that it
# cannot pass by being skipped, and executes the small notebook end to end with its table checked.
# Prints how long each step took. Environment: BUILD_DIR (default build), PYTHON.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build="${BUILD_DIR:-build}"
# shellcheck source=scripts/ensure_packages.sh
source scripts/ensure_packages.sh

t=$SECONDS
ensure_packages chromium
echo "ci_view: chromium installed in $((SECONDS - t)) s" >&2

t=$SECONDS
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
ctest --test-dir "$build" -R '^CliView\.RendersInHeadlessChromium$' --no-tests=error --output-on-failure | tee "$log"
if grep -q "Skipped" "$log"; then
  echo "ci_view: the browser test was skipped although Chromium is installed" >&2
  exit 1
fi
echo "ci_view: browser test in $((SECONDS - t)) s" >&2

t=$SECONDS
bash scripts/notebooks.sh --check quick_plate
echo "ci_view: quick_plate notebook in $((SECONDS - t)) s" >&2
