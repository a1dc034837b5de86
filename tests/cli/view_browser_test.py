#!/usr/bin/env python3
"""csfa view in a real browser: scans the flat plate, writes the page, loads it in headless Chromium
(swiftshader WebGL, all network sent to a dead proxy) and checks the screenshot.

Checks: the capture is not blank; the plate is drawn where the page's top view puts it (the page frames
the bounding box of part, points and probe targets with 10 % margin, centred, orthographic); the plate's
rectangle is filled; nothing is drawn far outside the framed box; the points are drawn in the colour ramp
(saturated blues, several shades), distinct from the background and from the grey part; and the replay
opened at a tenth of the probes (page.html#probe=N) shows correspondingly fewer points; seen from below
(#view=bottom) the plate is drawn but its points, measured on the top side, are not.

Exit 77 (ctest SKIP_RETURN_CODE) when no Chromium is installed. Python standard library only.
  view_browser_test.py --csfa build/bin/csfa --work DIR [--chromium PATH] [--keep-png FILE]
"""
import argparse
import os
import shutil
import struct
import subprocess
import sys
import zlib

BACKGROUND = (0x20, 0x24, 0x2B)
WIDTH, HEIGHT = 800, 600


def find_chromium(given):
    for name in [given, os.environ.get("CHROMIUM"), "chromium", "chromium-browser", "google-chrome"]:
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def read_png(path):
    """RGB rows of an 8-bit RGB or RGBA, non-interlaced PNG (what Chromium writes)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour in (2, 6) and interlace == 0, "unsupported PNG layout"
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = previous[i]
            c = previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * channels:x * channels + 3]) for x in range(width)])
        previous = line
    return rows


def stl_vertices(path):
    data = open(path, "rb").read()
    (count,) = struct.unpack("<I", data[80:84])
    out = []
    for f in range(count):
        v = struct.unpack("<12f", data[84 + 50 * f:84 + 50 * f + 48])
        out += [v[3:6], v[6:9], v[9:12]]
    return out


def ply_points(path):
    lines = open(path).read().splitlines()
    start = lines.index("end_header") + 1
    return [tuple(float(v) for v in line.split()[:3]) for line in lines[start:] if line.strip()]


def path_targets(path):
    rows = open(path).read().splitlines()[1:]
    return [tuple(float(v) for v in row.split(",")[1:4]) for row in rows if row]


def bbox(points):
    return [min(p[k] for p in points) for k in range(3)], [max(p[k] for p in points) for k in range(3)]


def run(cmd):
    result = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if result.returncode != 0:
        sys.exit("FAIL: %s exited %d: %s" % (" ".join(cmd), result.returncode, result.stderr.strip()))


def screenshot(chromium, page, png, work, view="top", extra=""):
    profile = os.path.join(work, "chromium-profile")
    shutil.rmtree(profile, ignore_errors=True)
    run([chromium, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--no-first-run", "--disable-quic", "--user-data-dir=" + profile, "--hide-scrollbars",
         # Any network request would go to a closed port: the page must render from the file alone.
         "--proxy-server=http://127.0.0.1:9", "--proxy-bypass-list=<-loopback>",
         "--window-size=%d,%d" % (WIDTH, HEIGHT), "--virtual-time-budget=8000", "--screenshot=" + png,
         "file://" + os.path.abspath(page) + "#view=" + view + "&panel=0" + extra])


def expected_rects(folder, stl):
    """Pixel rectangles (x0, y0, x1, y1) of the framed box and of the plate in the page's top view."""
    part = stl_vertices(stl)
    everything = part + ply_points(os.path.join(folder, "points.ply")) + path_targets(os.path.join(folder, "path.csv"))
    lo, hi = bbox(everything)
    centre = [(lo[k] + hi[k]) / 2 for k in range(2)]
    aspect = WIDTH / HEIGHT
    half = 0.55 * max(hi[1] - lo[1], (hi[0] - lo[0]) / aspect)
    scale = HEIGHT / (2 * half)  # pixels per mm

    def rect(a, b):
        return ((a[0] - centre[0]) * scale + WIDTH / 2, HEIGHT / 2 - (b[1] - centre[1]) * scale,
                (b[0] - centre[0]) * scale + WIDTH / 2, HEIGHT / 2 - (a[1] - centre[1]) * scale)

    plo, phi = bbox(part)
    return rect(lo, hi), rect(plo, phi)


def inside(x, y, r, margin):
    return r[0] - margin <= x <= r[2] + margin and r[1] - margin <= y <= r[3] + margin


def blue_pixels(rows, rect):
    return sum(1 for y in range(int(rect[1]), int(rect[3])) for x in range(int(rect[0]), int(rect[2]))
               if rows[y][x][2] > rows[y][x][0] + 30)


def check(rows, framed, plate):
    def far(c):
        return sum(abs(c[k] - BACKGROUND[k]) for k in range(3)) > 40

    drawn = [(x, y, c) for y, row in enumerate(rows) for x, c in enumerate(row) if far(c)]
    failures = []
    if len(drawn) < 0.15 * WIDTH * HEIGHT:
        failures.append("canvas nearly blank: %d drawn pixels" % len(drawn))
    outside = sum(1 for x, y, _ in drawn if not inside(x, y, framed, 12))
    if outside > 0.005 * max(len(drawn), 1):
        failures.append("%d drawn pixels outside the framed box %s" % (outside, [round(v) for v in framed]))
    inner = [(x, y) for y in range(int(plate[1]) + 4, int(plate[3]) - 4) for x in range(int(plate[0]) + 4, int(plate[2]) - 4)]
    filled = sum(1 for x, y in inner if far(rows[y][x]))
    if filled < 0.97 * max(len(inner), 1):
        failures.append("plate rectangle %s only %d of %d pixels drawn" % ([round(v) for v in plate], filled, len(inner)))
    # The ramp's colours are blue-dominant and saturated; the part is grey, the path yellow, probes red.
    blue = [rows[y][x] for x, y in inner if rows[y][x][2] > rows[y][x][0] + 30]
    if len(blue) < 0.5 * max(len(inner), 1):
        failures.append("points: only %d of %d plate pixels in the blue ramp" % (len(blue), len(inner)))
    shades = {(c[0] // 24, c[1] // 24, c[2] // 24) for c in blue}
    if len(shades) < 6:
        failures.append("points: %d shades only; the discovery-order ramp is missing" % len(shades))
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--csfa", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--chromium")
    parser.add_argument("--keep-png", help="copy the screenshot here")
    args = parser.parse_args()
    chromium = find_chromium(args.chromium)
    if not chromium:
        print("SKIP: no Chromium installed (apt-get install -y chromium)")
        return 77
    os.makedirs(args.work, exist_ok=True)
    folder, stl = os.path.join(args.work, "plate"), os.path.join(args.work, "plate.stl")
    page, png = os.path.join(args.work, "plate.html"), os.path.join(args.work, "plate.png")
    run([args.csfa, "scan", "--piece", "flat_plate", "--step", "3", "--kappa", "0", "--out", folder, "--quiet"])
    run([args.csfa, "mesh", "flat_plate", "--out", stl])
    run([args.csfa, "view", folder, "--out", page, "--color", "order", "--quiet"])
    if os.path.exists(png):
        os.remove(png)
    screenshot(chromium, page, png, args.work)
    if not os.path.exists(png):
        sys.exit("FAIL: Chromium wrote no screenshot")
    if args.keep_png:
        shutil.copyfile(png, args.keep_png)
    framed, plate = expected_rects(folder, stl)
    rows = read_png(png)
    failures = check(rows, framed, plate)
    # Replay: after a tenth of the probes about a tenth of the points exist (the part stays grey).
    probes = len(path_targets(os.path.join(folder, "path.csv")))
    early = os.path.join(args.work, "plate_early.png")
    screenshot(chromium, page, early, args.work, extra="&probe=%d" % (probes // 10))
    full, part = blue_pixels(rows, plate), blue_pixels(read_png(early), plate)
    if not 0.03 * full < part < 0.25 * full:
        failures.append("replay at probe %d: %d blue pixels against %d for the whole scan" % (probes // 10, part, full))
    # From below (screen up is -y) the image is the top view upside down; the grey plate hides the points
    # on its far side.
    below = os.path.join(args.work, "plate_below.png")
    screenshot(chromium, page, below, args.work, view="bottom")
    below_rows = read_png(below)
    mirrored = (plate[0], HEIGHT - plate[3], plate[2], HEIGHT - plate[1])
    grey = sum(1 for y in range(int(mirrored[1]) + 4, int(mirrored[3]) - 4)
               for x in range(int(mirrored[0]) + 4, int(mirrored[2]) - 4) if max(below_rows[y][x]) - min(below_rows[y][x]) < 12
               and below_rows[y][x][0] > 90)
    hidden = blue_pixels(below_rows, mirrored)
    if hidden > 0.01 * full or grey < 0.8 * (mirrored[2] - mirrored[0] - 8) * (mirrored[3] - mirrored[1] - 8):
        failures.append("from below: %d blue pixels (points seen through the part), %d grey" % (hidden, grey))
    for f in failures:
        print("FAIL: " + f)
    if not failures:
        print("ok: plate drawn in %s, framed box %s" % ([round(v) for v in plate], [round(v) for v in framed]))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
