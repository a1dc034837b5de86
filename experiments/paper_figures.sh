#!/usr/bin/env bash
# Figures 4-9, 12 and 13 of Poole et al. 2021: CSFA scans of the paper's test pieces with the simulated
# tri-laser (beam radius 5 mm, 0.01 mm noise, seed 1), Eq. (3) leaf from each piece's maximum
# curvature, and one figure per scan in the paper's style (points found in blue, the path in yellow).
#
#   Fig. 4a/4b  aerofoil segment at 3 mm and 10 mm sampling        fig04a_aerofoil_d3, fig04b_aerofoil_d10
#   Fig. 5      pipe with a cross-sectional hole                    fig05_pipe_with_hole
#   Fig. 6      flat plate with voids of several sizes              fig06_plate_with_voids
#   Fig. 7/8    bowl and sphere, R 150 mm, 3 mm                     fig07a_bowl, fig07b_sphere
#   Fig. 12     plate with a cut-out                                fig12_plate_with_cutout
#   Fig. 13     doubly-curved aerofoil mock-up                      fig13_doubly_curved_aerofoil
# (Fig. 10 is experiments/fig10_leaf_sweep.cpp.)
#
# Inputs: none (pieces are generated). Outputs: one `csfa scan` folder per figure in OUT (default
# out/figures) with points.ply, path.csv, path.ply, metrics.json, run.json, and <name>.png beside it;
# summary.csv with one row per figure.
# Command (after scripts/setup.sh; about a minute):
#   bash experiments/paper_figures.sh [OUT]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-out/figures}"
csfa="${CSFA:-build/bin/csfa}"
python="${PYTHON:-/usr/bin/python3}"
mkdir -p "$out"
kappa() { "$csfa" mesh --list | awk -v p="$1" '$1 == p { print $4 }'; }
echo "figure,piece,step_mm,points,coverage,largest_gap_mm,over_sampling,probes,rearrangements" > "$out/summary.csv"
run() {  # name piece step
  local name=$1 piece=$2 step=$3
  "$csfa" scan --piece "$piece" --step "$step" --kappa "$(kappa "$piece")" --out "$out/$name" --quiet > "$out/$name.json"
  "$python" scripts/plot_scan.py "$out/$name" "$out/$name.png" --title "$name: $piece, d = $step mm"
  "$python" - "$out/$name.json" "$name" "$piece" "$step" >> "$out/summary.csv" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
print(",".join([sys.argv[2], sys.argv[3], sys.argv[4], str(m["points"]), "%.6f" % m["coverage"],
                "%.3f" % m["largest_gap_mm"], "%.3f" % m["over_sampling"], str(m["probes"]), str(m["rearrangements"])]))
PY
  rm "$out/$name.json"
}
run fig04a_aerofoil_d3 aerofoil 3
run fig04b_aerofoil_d10 aerofoil 10
run fig05_pipe_with_hole pipe_with_hole 3
run fig06_plate_with_voids plate_with_voids 3
run fig07a_bowl bowl 3
run fig07b_sphere sphere 3
run fig12_plate_with_cutout plate_with_cutout 3
run fig13_doubly_curved_aerofoil doubly_curved_aerofoil 3
column -s, -t < "$out/summary.csv"
