#!/usr/bin/env bash
# Set up, build and run the whole test suite (GoogleTest under ctest).
#   bash scripts/test.sh               the suite, build/ (Release)
#   bash scripts/test.sh --sanitize    the suite under AddressSanitizer + UndefinedBehaviorSanitizer,
#                                      build-asan/ (CSFA_SANITIZE=ON; benchmarks, experiments and the
#                                      Python module, which python3 could not load, not built)
# Environment: BUILD_DIR, JOBS, CTEST_ARGS (extra ctest arguments, e.g. "-R 'Cli|MeshLoad'").
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ "${1:-}" = "--sanitize" ]; then
  export BUILD_DIR="${BUILD_DIR:-build-asan}"
  export CSFA_CMAKE_ARGS="${CSFA_CMAKE_ARGS:-} -DCSFA_SANITIZE=ON -DCSFA_BUILD_BENCH=OFF -DCSFA_BUILD_EXPERIMENTS=OFF -DCSFA_BUILD_PYTHON=OFF"
  # Any report fails the test that caused it.
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tests/lsan_suppressions.txt}"
elif [ -n "${1:-}" ]; then
  echo "usage: scripts/test.sh [--sanitize]" >&2
  exit 2
fi
bash scripts/setup.sh
# shellcheck disable=SC2086
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j "${JOBS:-$(nproc)}" ${CTEST_ARGS:-}
