#!/usr/bin/python3
"""Figure of one `csfa scan` output folder: discovered points (blue) and the probe path (yellow), in the
style of the paper's Figures 4-9, seen from above and from the side.

usage: plot_scan.py SCAN_DIR OUT.png [--title TEXT] [--max-path N]
Runs on Debian's /usr/bin/python3 with python3-numpy and python3-matplotlib.
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_ply_points(path):
    with open(path, "rb") as f:
        header = []
        while True:
            line = f.readline().decode("ascii", "replace").strip()
            header.append(line)
            if line == "end_header":
                break
        if "format ascii 1.0" not in header:
            sys.exit(f"{path}: only ASCII PLY written by csfa is supported")
        count = next(int(h.split()[2]) for h in header if h.startswith("element vertex"))
        data = np.loadtxt(f, max_rows=count, ndmin=2) if count else np.zeros((0, 6))
    return data[:, :3]


def read_path(path):
    targets, surface = [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            targets.append((float(row["target_x"]), float(row["target_y"]), float(row["target_z"])))
            surface.append(row["result"] == "surface")
    return np.array(targets).reshape(-1, 3), np.array(surface, dtype=bool)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scan_dir")
    ap.add_argument("out")
    ap.add_argument("--title", default="")
    ap.add_argument("--max-path", type=int, default=4000, help="draw at most the first N probes of the path")
    a = ap.parse_args()
    pts = read_ply_points(f"{a.scan_dir}/points.ply")
    targets, surface = read_path(f"{a.scan_dir}/path.csv")

    fig, axes = plt.subplots(1, 2, figsize=(12, 5.5))
    for ax, (i, j, names) in zip(axes, [(0, 1, ("x", "y")), (0, 2, ("x", "z"))]):
        ax.scatter(pts[:, i], pts[:, j], s=0.4, c="tab:blue", marker="x", linewidths=0.3, label="points found")
        n = min(len(targets), a.max_path)
        ax.plot(targets[:n, i], targets[:n, j], color="gold", lw=0.5, label=f"path (first {n} probes)")
        b = ~surface
        ax.scatter(targets[b, i], targets[b, j], s=2, c="tab:red", label="boundary probes")
        ax.set_xlabel(f"{names[0]} / mm")
        ax.set_ylabel(f"{names[1]} / mm")
        ax.set_aspect("equal", adjustable="datalim")
    axes[0].legend(loc="upper right", fontsize=7, markerscale=4)
    fig.suptitle(a.title or a.scan_dir)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)


if __name__ == "__main__":
    main()
