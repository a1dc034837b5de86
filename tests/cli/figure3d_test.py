#!/usr/bin/env python3
"""scripts/figure3d.py on a flat-plate scan seen from the top: the plate fills the middle of the image in
the paper's colours (the part grey, points blue, boundary probes red along the rims, some path yellow, white around),
and the same inputs give the same PNG. Exit 77 (ctest SKIP_RETURN_CODE) without VTK or an X server.
  figure3d_test.py --csfa build/bin/csfa --work DIR
"""
import argparse
import importlib.util
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--csfa", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    if importlib.util.find_spec("vtk") is None or not (os.environ.get("DISPLAY") or shutil.which("xvfb-run")):
        print("SKIP: needs Debian's python3-vtk9 and xvfb")
        return 77
    sys.path.insert(0, HERE)
    from view_browser_test import read_png  # noqa: E402  (standard-library PNG reader)

    os.makedirs(args.work, exist_ok=True)
    scan = os.path.join(args.work, "plate")
    subprocess.run([args.csfa, "scan", "--piece", "flat_plate", "--step", "6", "--kappa", "0", "--out", scan, "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)
    pngs = [os.path.join(args.work, "top%d.png" % i) for i in (1, 2)]
    for png in pngs:
        subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "figure3d.py"), scan, png, "--camera", "top",
                        "--size", "400,400", "--csfa", args.csfa], check=True)
    failures = []
    if open(pngs[0], "rb").read() != open(pngs[1], "rb").read():
        failures.append("two renders of the same scan differ")
    rows = read_png(pngs[0])
    h, w = len(rows), len(rows[0])

    def kind(c):
        r, g, b = c
        if r > 240 and g > 240 and b > 240:
            return "white"
        if b > r + 60 and b > g + 40:
            return "blue"
        if r > 150 and g < 80 and b < 80:
            return "red"
        if r > 180 and g > 150 and b < 90:
            return "yellow"
        return "other"

    counts = {}
    middle = [kind(rows[y][x]) for y in range(h // 4, 3 * h // 4) for x in range(w // 4, 3 * w // 4)]
    for k in middle:
        counts[k] = counts.get(k, 0) + 1
    # At d = 6 mm the point sprites (0.6 d wide) leave the grey part visible between them.
    if counts.get("blue", 0) < 0.2 * len(middle) or counts.get("white", 0) > 0.01 * len(middle):
        failures.append("middle of the image is not the plate covered with blue points: %s" % counts)
    corners = [kind(rows[y][x]) for y in (2, h - 3) for x in (2, w - 3)]
    if corners != ["white"] * 4:
        failures.append("corners are not background: %s" % corners)
    rim = [kind(rows[y][x]) for y in range(h) for x in list(range(0, w // 8)) + list(range(7 * w // 8, w))]
    if rim.count("red") < 50:
        failures.append("no boundary probes (red) along the rims: %d red pixels" % rim.count("red"))
    if not any(kind(c) == "yellow" for row in rows for c in row):
        failures.append("no path (yellow) drawn")
    for f in failures:
        print("FAIL: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
