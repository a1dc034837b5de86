#!/usr/bin/env bash
# Installs csfa's Debian 12 packages (only those missing; safe to rerun) and builds into build/.
# Environment: BUILD_DIR (default build), JOBS (default: all cores), CSFA_CMAKE_ARGS (extra cmake args).
# BUILD_TARGETS (default: all), e.g. "test_io test_mesh". --packages-only: install the packages, do not
# build (scripts/fuzz.sh builds its own way).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ $# -gt 1 ] || { [ $# -eq 1 ] && [ "$1" != "--packages-only" ]; }; then
  echo "usage: bash scripts/setup.sh [--packages-only]" >&2
  exit 2
fi

packages=(
  cmake ninja-build g++ pkg-config ccache
  libpcl-dev libcgal-dev libeigen3-dev libembree-dev libassimp-dev libboost-all-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libnanoflann-dev
  liborocos-kdl-dev parallel libfcl-dev libompl-dev
  libocct-foundation-dev libocct-modeling-data-dev libocct-modeling-algorithms-dev
  python3-numpy python3-matplotlib
  pybind11-dev python3-pybind11 python3-pytest python3-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "setup: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

if [ "${1:-}" = "--packages-only" ]; then exit 0; fi

build="${BUILD_DIR:-build}"
jobs="${JOBS:-$(nproc)}"
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# shellcheck disable=SC2086
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" ${CSFA_CMAKE_ARGS:-} >&2
targets=()
# shellcheck disable=SC2206
if [ -n "${BUILD_TARGETS:-}" ]; then targets=(--target ${BUILD_TARGETS}); fi
cmake --build "$build" -j "$jobs" "${targets[@]}" >&2
