#!/usr/bin/env bash
# Figures 4-9, 12 and 13 of Poole et al. 2021: CSFA scans of the paper's test pieces with the simulated
# tri-laser (beam radius 5 mm, 0.01 mm noise, seed 1), Eq. (3) leaf from each piece's maximum
# curvature, and figures per scan in the paper's style: <name>_3d.png (scripts/figure3d.py: the part
# shaded, points found in blue, the path in yellow, boundary probes in red, from each figure's camera,
# with a discovery-order panel) and <name>.png (scripts/plot_scan.py: top and side projections, which
# show the raster's regularity that a perspective hides).
#
#   Fig. 4a/4b  aerofoil segment at 3 mm and 10 mm sampling,        fig04a_aerofoil_d3, fig04b_aerofoil_d10
#               scanline order (a raster on a singly-curved part)
#   Fig. 5      pipe with a cross-sectional hole                    fig05_pipe_with_hole
#   Fig. 6      flat plate with voids of several sizes              fig06_plate_with_voids
#   Fig. 7      bowl and sphere, R 150 mm, 3 mm                     fig07a_bowl, fig07b_sphere
#   Fig. 8      bowl, scanline order without a preferred direction  fig08_bowl_scanline
#               (the irregular raster)
#   Fig. 9      bowl, scanline order with --prefer 1,0,0 (circles   fig09_bowl_scanline_prefer
#               and re-arrangements)
#   Fig. 12     plate with a cut-out                                fig12_plate_with_cutout
#   Fig. 13     doubly-curved aerofoil mock-up                      fig13_doubly_curved_aerofoil
# (Fig. 10 is experiments/fig10_leaf_sweep.cpp.)
#
# Inputs: none (pieces are generated). Outputs: one `csfa scan` folder per figure in OUT (default
# out/figures) with points.ply, path.csv, path.ply, metrics.json, run.json, and <name>.png and
# <name>_3d.png beside it; summary.csv with one row per figure. The 3D figures need Debian's
# python3-vtk9 and, without a display, xvfb (installed here when missing).
# Figs. 4, 8 and 9 use `--order scanline` (and Fig. 9 `--prefer 1,0,0`); the others Algorithm 2's stack.
# Command (after scripts/setup.sh; about three minutes):
#   bash experiments/paper_figures.sh [OUT]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-out/figures}"
csfa="${CSFA:-build/bin/csfa}"
python="${PYTHON:-/usr/bin/python3}"
mkdir -p "$out"
# shellcheck source=scripts/ensure_packages.sh
source scripts/ensure_packages.sh
ensure_packages python3-vtk9 xvfb xauth
kappa() { "$csfa" mesh --list | awk -v p="$1" '$1 == p { print $4 }'; }
echo "figure,piece,step_mm,points,coverage,largest_gap_mm,over_sampling,probes,rearrangements,order" > "$out/summary.csv"
run() {  # name piece step camera [scan options...] (figure3d.py --camera: preset or azimuth,elevation)
  local name=$1 piece=$2 step=$3 camera=$4
  shift 4
  local title="$name: $piece, d = $step mm${*:+, $*}"
  "$csfa" scan --piece "$piece" --step "$step" --kappa "$(kappa "$piece")" "$@" --out "$out/$name" --quiet > "$out/$name.json"
  "$python" scripts/plot_scan.py "$out/$name" "$out/$name.png" --title "$title"
  with_display "$python" scripts/figure3d.py "$out/$name" "$out/${name}_3d.png" --csfa "$csfa" --camera="$camera" \
    --size 800,600 --panel2d --title "$title"
  "$python" - "$out/$name.json" "$name" "$piece" "$step" "${*:-lifo}" >> "$out/summary.csv" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
print(",".join([sys.argv[2], sys.argv[3], sys.argv[4], str(m["points"]), "%.6f" % m["coverage"],
                "%.3f" % m["largest_gap_mm"], "%.3f" % m["over_sampling"], str(m["probes"]), str(m["rearrangements"]),
                sys.argv[5].replace("--order ", "").replace(" --prefer ", " prefer ").replace(",", " ")]))
PY
  rm "$out/$name.json"
}
run fig04a_aerofoil_d3 aerofoil 3 -35,40 --order scanline
run fig04b_aerofoil_d10 aerofoil 10 -35,40 --order scanline
run fig05_pipe_with_hole pipe_with_hole 3 -30,25
run fig06_plate_with_voids plate_with_voids 3 -20,60
run fig07a_bowl bowl 3 -30,60
run fig07b_sphere sphere 3 -35,30
run fig08_bowl_scanline bowl 3 -30,60 --order scanline
run fig09_bowl_scanline_prefer bowl 3 -30,60 --order scanline --prefer 1,0,0
run fig12_plate_with_cutout plate_with_cutout 3 -20,60
run fig13_doubly_curved_aerofoil doubly_curved_aerofoil 3 -35,40
column -s, -t < "$out/summary.csv"
