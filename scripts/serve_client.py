#!/usr/bin/env python3
"""A small controller for `csfa serve` (JSON Lines; protocol in README.md, "csfa serve").

It stands in for a robot with a sensor: every target the planner sends is answered either from an
analytic cylinder seen through a simulated tri-laser (three parallel beams 120 degrees apart on a 5 mm
circle, valid range 25-35 mm, as csfa's own simulator) or from a recorded readings.csv. Standard
library only; run it with Debian's /usr/bin/python3.

  # over a pipe: the client starts csfa serve itself
  serve_client.py --cylinder 60,200 -- build/bin/csfa serve --step 3 --online \\
      --start 60,0,0 --start-normal 1,0,0 --reach -100,-100,-110,100,100,110 --out scans/cyl
  # over TCP: csfa serve --listen 127.0.0.1:5000 ... in another shell, then
  serve_client.py --cylinder 60,200 --connect 127.0.0.1:5000
  # answer from a log instead (byte-identical to the scan that wrote it)
  serve_client.py --replay scans/part/readings.csv -- build/bin/csfa serve ...
"""
import argparse
import csv
import json
import math
import socket
import subprocess
import sys


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def unit(a):
    n = math.sqrt(dot(a, a))
    return scale(a, 1.0 / n)


def tangent_frame(n):
    """Section 2 of the paper: the basis vector with the smallest |n_i|, Gram-Schmidt against n."""
    i = min(range(3), key=lambda k: (abs(n[k]), k))
    e = [0.0, 0.0, 0.0]
    e[i] = 1.0
    x = unit(sub(e, scale(n, dot(e, n))))
    return x, cross(n, x)


class Cylinder:
    """The outside of the cylinder x^2 + y^2 = r^2, |z| <= length / 2 (open ends), mm."""

    def __init__(self, radius, length):
        self.r, self.half = radius, length / 2.0

    def hit(self, o, d):
        """Nearest ray parameter t > 0 where o + t d meets the outside of the surface, or None."""
        a = d[0] ** 2 + d[1] ** 2
        if a < 1e-15:
            return None
        b = 2.0 * (o[0] * d[0] + o[1] * d[1])
        c = o[0] ** 2 + o[1] ** 2 - self.r ** 2
        disc = b * b - 4 * a * c
        if disc < 0:
            return None
        t = (-b - math.sqrt(disc)) / (2 * a)  # the entry point: the outer side
        if t <= 0 or abs(o[2] + t * d[2]) > self.half:
            return None
        return t

    def area(self):
        return 2 * math.pi * self.r * 2 * self.half


class TriLaser:
    def __init__(self, surface, beam_radius=5.0, min_range=25.0, max_range=35.0):
        self.surface, self.radius, self.lo, self.hi = surface, beam_radius, min_range, max_range

    def measure(self, origin, direction):
        d = unit(direction)
        u, v = tangent_frame(d)
        hits = []
        for k in range(3):
            t = 2 * math.pi * k / 3
            start = add(origin, add(scale(u, self.radius * math.cos(t)), scale(v, self.radius * math.sin(t))))
            rng = self.surface.hit(start, d)
            if rng is None or not (self.lo <= rng <= self.hi):
                return None
            hits.append(add(start, scale(d, rng)))
        n = unit(cross(sub(hits[1], hits[0]), sub(hits[2], hits[0])))
        if dot(n, d) > 0:
            n = scale(n, -1.0)
        t = dot(sub(hits[0], origin), n) / dot(d, n)  # where the tool axis crosses the plane
        return add(origin, scale(d, t)), n


class Log:
    """Answers the k-th target with the k-th line of a readings.csv."""

    def __init__(self, path):
        with open(path, newline="") as f:
            self.rows = list(csv.DictReader(f))

    def measure_id(self, k):
        row = self.rows[k]
        if row["result"] != "surface":
            return None
        p = [float(row[c]) for c in ("point_x", "point_y", "point_z")]
        n = [float(row[c]) for c in ("normal_x", "normal_y", "normal_z")]
        return p, n


def run(reader, writer, answer, log=sys.stderr):
    """Answers targets until `done`; returns the done message."""
    for line in reader:
        msg = json.loads(line)
        kind = msg.get("type")
        if kind == "target":
            reading = answer(msg)
            if reading is None:
                reply = {"type": "no_data", "id": msg["id"]}
            else:
                reply = {"type": "reading", "id": msg["id"], "point": list(reading[0]), "normal": list(reading[1])}
            writer.write(json.dumps(reply) + "\n")
            writer.flush()
        elif kind == "error":
            raise RuntimeError("csfa serve refused an answer: " + msg["message"])
        elif kind == "done":
            return msg
    raise RuntimeError("csfa serve ended without done")


def answerer(args):
    if args.replay:
        log = Log(args.replay)
        return lambda msg: log.measure_id(msg["id"])
    r, length = (float(x) for x in args.cylinder.split(","))
    laser = TriLaser(Cylinder(r, length))
    return lambda msg: laser.measure(tuple(msg["origin"]), tuple(msg["direction"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    source = ap.add_mutually_exclusive_group(required=True)
    source.add_argument("--cylinder", metavar="R,LENGTH", help="answer from an analytic cylinder (mm)")
    source.add_argument("--replay", metavar="READINGS_CSV", help="answer from a recorded readings.csv")
    ap.add_argument("--connect", metavar="HOST:PORT", help="talk to csfa serve --listen over TCP")
    ap.add_argument("serve", nargs="*", help="the csfa serve command line (pipe mode), after --")
    args = ap.parse_args()
    answer = answerer(args)
    if args.connect:
        host, port = args.connect.rsplit(":", 1)
        with socket.create_connection((host, int(port))) as s:
            f = s.makefile("rw", encoding="utf-8", newline="\n")
            done = run(f, f, answer)
    else:
        if not args.serve:
            ap.error("give the csfa serve command after --, or --connect HOST:PORT")
        p = subprocess.Popen(args.serve, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        done = run(p.stdout, p.stdin, answer)
        p.stdin.close()
        if p.wait() != 0:
            raise RuntimeError("csfa serve exited with %d" % p.returncode)
    print(json.dumps(done))


if __name__ == "__main__":
    main()
