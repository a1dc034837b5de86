#!/usr/bin/env bash
# Builds one libFuzzer target with clang (-fsanitize=fuzzer,address,undefined) into build-fuzz/ and runs it.
#   bash scripts/fuzz.sh TARGET SECONDS     fuzz for that long (corpus grows in build-fuzz/corpus/TARGET)
#   bash scripts/fuzz.sh TARGET --runs N    N inputs from the seed corpus on (CI)
#   bash scripts/fuzz.sh --list             the targets
# Targets: fuzz_mesh_stl, fuzz_mesh_obj, fuzz_mesh_ply, fuzz_mesh_off, fuzz_point_cloud. Seeds are in
# tests/fuzz/corpus/TARGET; a finding is written to build-fuzz/findings/TARGET/ and ends the run with a
# non-zero exit code. Installs clang and its runtime (Debian) when missing. Environment: BUILD_DIR
# (default build-fuzz), JOBS.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
targets=(fuzz_mesh_stl fuzz_mesh_obj fuzz_mesh_ply fuzz_mesh_off fuzz_point_cloud fuzz_readings fuzz_serve_message)
usage() { echo "usage: scripts/fuzz.sh TARGET SECONDS | TARGET --runs N | --list" >&2; exit 2; }
if [ "${1:-}" = "--list" ]; then printf '%s\n' "${targets[@]}"; exit 0; fi
[ $# -ge 2 ] || usage
target=$1
[[ " ${targets[*]} " == *" $target "* ]] || { echo "fuzz.sh: unknown target '$target'" >&2; usage; }
if [ "$2" = "--runs" ]; then
  [[ "${3:-}" =~ ^[0-9]+$ ]] || usage
  limit=(-runs="$3")
else
  [[ "$2" =~ ^[0-9]+$ ]] || usage
  limit=(-max_total_time="$2")
fi

bash scripts/setup.sh --packages-only
missing=()
for p in clang libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "fuzz.sh: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

build="${BUILD_DIR:-build-fuzz}"
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  "${launcher[@]}" -DCSFA_BUILD_FUZZERS=ON -DCSFA_BUILD_TESTS=OFF -DCSFA_BUILD_BENCH=OFF \
  -DCSFA_BUILD_EXPERIMENTS=OFF -DCSFA_BUILD_APPS=OFF >&2
cmake --build "$build" -j "${JOBS:-$(nproc)}" --target "$target" >&2

corpus="$build/corpus/$target"
findings="$build/findings/$target"
mkdir -p "$corpus" "$findings"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tests/lsan_suppressions.txt}"
# New inputs go to the first corpus folder (build-fuzz), the seeds in the repository stay as they are.
"$build/fuzz/$target" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$findings/" \
  -print_final_stats=1 "$corpus" "tests/fuzz/corpus/$target"
