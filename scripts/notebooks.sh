#!/usr/bin/env bash
# Executes the notebooks in notebooks/ and exports each to notebooks-exports/<name>.html with its figures;
# the notebooks also refresh the tables they produce (notebooks-exports/<study>/*.csv).
#
#   bash scripts/notebooks.sh [NAME...]          execute all notebooks (or the named ones) and export them
#   bash scripts/notebooks.sh --check [NAME...]  execute them into a temporary folder, compare every table
#                                                they write with the committed one, and, for a full check,
#                                                the test-piece report's table (scripts/make_report.py,
#                                                wall times left out); exit 1 if any export is stale
#   bash scripts/notebooks.sh --check quick_plate   the small notebook CI runs (well under a minute)
#
# Notebooks: quick_plate (seconds), online_leaf (~15 s), paper_figures (~2 min), fig10_leaf_sweep (~3 min on
# two cores). They call build/bin/csfa and build/experiments/* (build first: bash scripts/setup.sh).
# Needs Debian's jupyter-nbconvert and python3-ipykernel (installed here when missing), and for
# paper_figures python3-vtk9 and xvfb. Environment: PYTHON (default /usr/bin/python3), BUILD_DIR (build).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
python="${PYTHON:-/usr/bin/python3}"
build="${BUILD_DIR:-build}"
check=0
if [ "${1:-}" = "--check" ]; then check=1; shift; fi
all=(quick_plate online_leaf paper_figures fig10_leaf_sweep)
names=("$@")
((${#names[@]})) || names=("${all[@]}")
for n in "${names[@]}"; do
  [ -f "notebooks/$n.ipynb" ] || { echo "notebooks.sh: no notebook notebooks/$n.ipynb (have: ${all[*]})" >&2; exit 2; }
done
[ -x "$build/bin/csfa" ] || { echo "notebooks.sh: $build/bin/csfa is not built (bash scripts/setup.sh)" >&2; exit 2; }

# shellcheck source=scripts/ensure_packages.sh
source scripts/ensure_packages.sh
ensure_packages jupyter-nbconvert python3-ipykernel python3-nbformat python3-numpy python3-matplotlib
if [[ " ${names[*]} " == *" paper_figures "* ]]; then ensure_packages python3-vtk9 xvfb xauth; fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# A kernel that runs $python, whatever `python3` on PATH is.
mkdir -p "$tmp/jupyter/kernels/csfa-python"
printf '{"argv": ["%s", "-Xfrozen_modules=off", "-m", "ipykernel_launcher", "-f", "{connection_file}"], "display_name": "csfa Python", "language": "python"}\n' \
  "$python" > "$tmp/jupyter/kernels/csfa-python/kernel.json"
export JUPYTER_PATH="$tmp/jupyter" CSFA_ROOT="$PWD" CSFA_BUILD="$build" PYTHON="$python"
if ((check)); then export CSFA_EXPORTS="$tmp/exports"; html_dir="$tmp/html"; else export CSFA_EXPORTS="$PWD/notebooks-exports"; html_dir=notebooks-exports; fi
mkdir -p "$CSFA_EXPORTS" "$html_dir"

for n in "${names[@]}"; do
  start=$SECONDS
  "$python" -m nbconvert --to html --execute --ExecutePreprocessor.timeout=1800 \
    --ExecutePreprocessor.kernel_name=csfa-python --output-dir "$html_dir" --output "$n" "notebooks/$n.ipynb" \
    > "$tmp/$n.log" 2>&1 || { cat "$tmp/$n.log" >&2; echo "notebooks.sh: $n failed" >&2; exit 1; }
  # Every notebook plots; an export without an image means the figures were lost (e.g. a non-inline backend).
  grep -q '<img src="data:image/' "$html_dir/$n.html" || { echo "notebooks.sh: $n exported no figure" >&2; exit 1; }
  echo "notebooks.sh: $n executed in $((SECONDS - start)) s -> $html_dir/$n.html" >&2
done
((check)) || exit 0

"$python" scripts/compare_exports.py "$CSFA_EXPORTS" notebooks-exports || stale=1
if ((${#names[@]} == ${#all[@]})); then
  "$python" scripts/make_report.py --csfa "$build/bin/csfa" --out "$tmp/test-pieces" > /dev/null
  "$python" scripts/compare_exports.py --report "$tmp/test-pieces/README.md" notebooks-exports/test-pieces/README.md || stale=1
fi
if [ -n "${stale:-}" ]; then
  echo "notebooks.sh --check: stale exports; regenerate with: bash scripts/notebooks.sh (and scripts/make_report.py)" >&2
  exit 1
fi
echo "notebooks.sh --check: every regenerated table equals the committed one" >&2
