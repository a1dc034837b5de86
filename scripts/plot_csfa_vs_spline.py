#!/usr/bin/python3
"""Side-by-side figures of CSFA against the spline-surface baseline, one per test piece: the points each
planner found (blue) with its probe path (yellow) and its no-data probes (red), seen from above (top
row) and from the side (bottom row), in the style of scripts/plot_scan.py. Columns: CSFA --online, the
spline's height form, the spline's parametric form.

usage: plot_csfa_vs_spline.py DUMP_DIR OUT_DIR [--step 3] [--table OUT_DIR/table.csv] [--max-path N]
DUMP_DIR is what `experiments/csfa_vs_spline --dump DUMP_DIR` wrote (<piece>_d<step>_<planner>_points.csv
and _probes.csv); the figures are OUT_DIR/<piece>_d<step>.png. Coverage and probe counts in the panel
titles come from the table when it is there.
Runs on Debian's /usr/bin/python3 with python3-numpy and python3-matplotlib.
"""
import argparse
import csv
import glob
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PLANNERS = [("csfa-online", "CSFA (online leaf)"), ("spline-height", "spline, height form"),
            ("spline-parametric", "spline, parametric form")]


def read_csv(path, cols):
    with open(path, newline="") as f:
        rows = [[float(r[c]) for c in cols] for r in csv.DictReader(f)]
    return np.array(rows).reshape(-1, len(cols))


def read_table(path):
    out = {}
    if not os.path.exists(path):
        return out
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            out[(r["piece"], r["step_mm"], r["planner"])] = r
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dump_dir")
    ap.add_argument("out_dir")
    ap.add_argument("--step", default="3")
    ap.add_argument("--table", default="")
    ap.add_argument("--max-path", type=int, default=30000, help="draw at most the first N probes of the path")
    a = ap.parse_args()
    table = read_table(a.table or os.path.join(a.out_dir, "table.csv"))
    suffix = f"_d{a.step}_csfa-online_points.csv"
    pieces = sorted(os.path.basename(p)[: -len(suffix)] for p in glob.glob(os.path.join(a.dump_dir, "*" + suffix)))
    if not pieces:
        raise SystemExit(f"{a.dump_dir}: no *{suffix}: run experiments/csfa_vs_spline --dump first")
    for piece in pieces:
        fig, axes = plt.subplots(2, 3, figsize=(16, 9.5))
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)  # one scale for all panels of a view
        for col, (key, label) in enumerate(PLANNERS):
            stem = os.path.join(a.dump_dir, f"{piece}_d{a.step}_{key}")
            if not os.path.exists(stem + "_points.csv"):
                for ax in axes[:, col]:
                    ax.set_axis_off()
                continue
            pts = read_csv(stem + "_points.csv", ["x", "y", "z"])
            probes = read_csv(stem + "_probes.csv", ["x", "y", "z", "surface"])
            row = table.get((piece, a.step, key))
            title = label
            if row and not row["coverage"].startswith("error"):
                title += (f"\ncoverage {100 * float(row['coverage']):.1f} %, {row['probes']} probes, "
                          f"{row['no_data_probes']} no data")
            for ax, (i, j, names) in zip(axes[:, col], [(0, 1, ("x", "y")), (0, 2, ("x", "z"))]):
                n = min(len(probes), a.max_path)
                ax.plot(probes[:n, i], probes[:n, j], color="gold", lw=0.25, alpha=0.7, zorder=1, label="path")
                ax.scatter(pts[:, i], pts[:, j], s=2.0, c="tab:blue", marker=".", linewidths=0, zorder=2,
                           label="points found")
                b = probes[:, 3] < 0.5
                ax.scatter(probes[b, i], probes[b, j], s=1.0, c="tab:red", zorder=3, label="no-data probes")
                ax.set_xlabel(f"{names[0]} / mm")
                ax.set_ylabel(f"{names[1]} / mm")
            both = np.vstack([pts, probes[:, :3]])
            if len(both):
                lo, hi = np.minimum(lo, both.min(axis=0)), np.maximum(hi, both.max(axis=0))
            axes[0, col].set_title(title, fontsize=10)
        pad = 0.03 * (hi - lo).max()
        for ax, (i, j) in [(ax, ij) for row, ij in zip(axes, [(0, 1), (0, 2)]) for ax in row]:
            ax.set_xlim(lo[i] - pad, hi[i] + pad)
            ax.set_ylim(lo[j] - pad, hi[j] + pad)
            ax.set_aspect("equal", adjustable="box")
        axes[0, 0].legend(loc="upper right", fontsize=7, markerscale=6)
        fig.suptitle(f"{piece}, d = {a.step} mm: CSFA against the global spline raster (top: x-y, bottom: x-z)")
        fig.tight_layout()
        out = os.path.join(a.out_dir, f"{piece}_d{a.step}.png")
        fig.savefig(out, dpi=90)
        plt.close(fig)
        print(out)


if __name__ == "__main__":
    main()
