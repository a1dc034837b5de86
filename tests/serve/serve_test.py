#!/usr/bin/env python3
"""`csfa serve` against the shipped client (scripts/serve_client.py), as ctest runs it.

  serve_test.py CSFA CASE     CASE: pipe | tcp | identical | protocol

pipe, tcp  the client answers from an analytic cylinder; the scan must cover >= 99 % of it (within d,
           outside the beam-radius band at the open ends), and pipe and TCP give the same points.ply.
identical  the same readings through the simulator (csfa scan --record), csfa replay and csfa serve
           give byte-identical points.ply and path.csv.
protocol   malformed and out-of-order answers get an error naming the field and change nothing; the
           end of input before done publishes nothing and exits 2.
"""
import json
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "scripts"))
import serve_client  # noqa: E402

STEP = 3.0
RADIUS, LENGTH = 60.0, 200.0
CYLINDER_ARGS = ["--step", "3", "--online", "--start", "60,0,0", "--start-normal", "1,0,0",
                 "--reach", "-100,-100,-110,100,100,110", "--quiet"]


def read_ply_points(path):
    with open(path) as f:
        n = 0
        for line in f:
            if line.startswith("element vertex"):
                n = int(line.split()[2])
            if line.strip() == "end_header":
                break
        return [tuple(float(v) for v in f.readline().split()[:3]) for _ in range(n)]


def cylinder_coverage(points, seed=1, samples=40000, band=5.0):
    """Share of uniform samples of the cylinder (outside the end bands) with a point within STEP."""
    grid = {}
    for p in points:
        grid.setdefault(tuple(int(math.floor(c / STEP)) for c in p), []).append(p)
    rng = random.Random(seed)
    covered = total = 0
    for _ in range(samples):
        a, z = rng.uniform(0, 2 * math.pi), rng.uniform(-LENGTH / 2, LENGTH / 2)
        if abs(z) > LENGTH / 2 - band:
            continue
        s = (RADIUS * math.cos(a), RADIUS * math.sin(a), z)
        total += 1
        c = tuple(int(math.floor(v / STEP)) for v in s)
        near = any(math.dist(s, p) <= STEP
                   for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)
                   for p in grid.get((c[0] + dx, c[1] + dy, c[2] + dz), ()))
        covered += near
    return covered / total


def serve_pipe(csfa, args, answer, out):
    p = subprocess.Popen([csfa, "serve", *args, "--out", out], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                         text=True)
    done = serve_client.run(p.stdout, p.stdin, answer)
    p.stdin.close()
    assert p.wait() == 0, "csfa serve failed"
    return done


def serve_tcp(csfa, args, answer, out):
    p = subprocess.Popen([csfa, "serve", *args, "--listen", "127.0.0.1:0", "--out", out],
                         stderr=subprocess.PIPE, text=True)
    port = None
    for line in p.stderr:  # "serve: listening on port N" comes before the accept
        m = re.search(r"listening on port (\d+)", line)
        if m:
            port = int(m.group(1))
            break
    assert port, "csfa serve did not say where it listens"
    import socket
    with socket.create_connection(("127.0.0.1", port)) as s:
        f = s.makefile("rw", encoding="utf-8", newline="\n")
        done = serve_client.run(f, f, answer)
    p.stderr.read()
    assert p.wait() == 0, "csfa serve (tcp) failed"
    return done


def cylinder_answer():
    laser = serve_client.TriLaser(serve_client.Cylinder(RADIUS, LENGTH))
    return lambda msg: laser.measure(tuple(msg["origin"]), tuple(msg["direction"]))


def case_pipe_tcp(csfa, tmp, how):
    out = os.path.join(tmp, how)
    done = (serve_pipe if how == "pipe" else serve_tcp)(csfa, CYLINDER_ARGS,
                                                       cylinder_answer(), out)
    for f in ("points.ply", "path.csv", "readings.csv", "run.json", "metrics.json"):
        assert os.path.exists(os.path.join(out, f)), f
    points = read_ply_points(os.path.join(out, "points.ply"))
    assert done["points"] == len(points)
    cov = cylinder_coverage(points)
    over = len(points) * STEP ** 2 / serve_client.Cylinder(RADIUS, LENGTH).area()
    print("%s: %d points, cylinder coverage %.4f, over-sampling %.3f" % (how, len(points), cov, over))
    assert cov >= 0.99, cov
    assert 0.5 < over < 1.5, over
    if how == "tcp":  # the transport changes nothing
        serve_pipe(csfa, CYLINDER_ARGS, cylinder_answer(), os.path.join(tmp, "pipe"))
        for name in ("points.ply", "path.csv", "readings.csv"):
            assert same(out, os.path.join(tmp, "pipe"), name), name


def same(a, b, name):
    with open(os.path.join(a, name), "rb") as x, open(os.path.join(b, name), "rb") as y:
        return x.read() == y.read()


def case_identical(csfa, tmp):
    scan, replay, served = (os.path.join(tmp, n) for n in ("scan", "replay", "serve"))
    planner = ["--step", "3", "--kappa", "0"]
    subprocess.run([csfa, "scan", "--piece", "plate_with_voids", *planner, "--record", "--quiet", "--out", scan],
                   check=True, stdout=subprocess.DEVNULL)
    conf = json.load(open(os.path.join(scan, "run.json")))["configuration"]
    reach = ",".join(repr(v) for v in conf["workspace_min"] + conf["workspace_max"])
    subprocess.run([csfa, "replay", "--readings", os.path.join(scan, "readings.csv"), *planner, "--reach", reach,
                    "--quiet", "--out", replay], check=True, stdout=subprocess.DEVNULL)
    start = ",".join(repr(v) for v in conf["start_point"])
    normal = ",".join(repr(v) for v in conf["start_normal"])
    log = serve_client.Log(os.path.join(scan, "readings.csv"))
    serve_pipe(csfa, [*planner, "--reach", reach, "--start", start, "--start-normal", normal, "--quiet"],
               lambda msg: log.measure_id(msg["id"]), served)
    for name in ("points.ply", "path.csv", "readings.csv"):
        assert same(scan, replay, name), "replay " + name
        assert same(scan, served, name), "serve " + name
    print("scan, replay and serve: identical points.ply, path.csv and readings.csv")


def case_protocol(csfa, tmp):
    out = os.path.join(tmp, "proto")
    p = subprocess.Popen([csfa, "serve", *CYLINDER_ARGS, "--out", out], stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    answer = cylinder_answer()
    target = json.loads(p.stdout.readline())
    assert target["type"] == "target" and target["id"] == 0, target
    bad = {
        "not json": "not a JSON object",
        '{"id":0}': "type",
        '{"type":"reading","id":0,"point":[1,2],"normal":[1,0,0]}': "point",
        '{"type":"reading","id":0,"point":[1,2,3]}': "normal",
        '{"type":"reading","id":5,"point":[1,2,3],"normal":[1,0,0]}': "id",
        '{"type":"measurement","id":0}': "type",
        '{"type":"reading","id":0,"point":[1,2,3],"normal":[0,0,0]}': "normal",
    }
    for line, field in bad.items():
        p.stdin.write(line + "\n")
        p.stdin.flush()
        reply = json.loads(p.stdout.readline())
        assert reply["type"] == "error" and field in reply["message"], (line, reply)
    # The state is unchanged: the right answer to target 0 is taken, and target 1 follows.
    m = answer(target)
    p.stdin.write(json.dumps({"type": "reading", "id": 0, "point": list(m[0]), "normal": list(m[1])}) + "\n")
    p.stdin.flush()
    nxt = json.loads(p.stdout.readline())
    assert nxt["type"] == "target" and nxt["id"] == 1, nxt
    p.stdin.close()  # the end of input before done
    err = p.stderr.read()
    code = p.wait()
    assert code == 2, code
    assert len(err.strip().splitlines()) == 1 and "before the scan was done" in err, err
    assert not os.path.exists(out), "a folder was published"
    assert not [f for f in os.listdir(tmp) if f.startswith(".proto")], os.listdir(tmp)
    print("protocol errors answered, nothing published at the end of input")


def main():
    csfa, case = sys.argv[1], sys.argv[2]
    tmp = tempfile.mkdtemp(prefix="csfa_serve_")
    try:
        if case in ("pipe", "tcp"):
            case_pipe_tcp(csfa, tmp, case)
        elif case == "identical":
            case_identical(csfa, tmp)
        elif case == "protocol":
            case_protocol(csfa, tmp)
        else:
            sys.exit("unknown case " + case)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
