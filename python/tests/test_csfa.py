"""The csfa module against the CLI: the same points, path and metrics; errors named by option; unknown
options refused; the GIL released during a scan; arrays that are views of the result."""
import gc
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import csfa

CLI = os.environ.get("CSFA_CLI")
needs_cli = pytest.mark.skipif(not CLI, reason="CSFA_CLI (the csfa binary) not given")
ROBOT = {"robot": "ur10e", "base": [-700.0, 0.0, -200.0]}


def cli_scan(tmp_path, *args):
    out = tmp_path / "cli"
    subprocess.run([CLI, "scan", "--quiet", "--out", str(out), *args], check=True, stdout=subprocess.DEVNULL)
    return out


def cli_error(tmp_path, *args):
    r = subprocess.run([CLI, "scan", "--quiet", "--out", str(tmp_path / "cli"), *args],
                       capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    return r.stderr.strip()


def ply_rows(path):
    lines = path.read_text().splitlines()
    return lines[lines.index("end_header") + 1:]


def fixed(*columns):
    """Rows as the CLI writes them ("%.6f", correctly rounded in both)."""
    return ["%.6f %.6f %.6f %.6f %.6f %.6f" % tuple(p) for p in np.hstack(columns)]


def path_rows(r):
    rows = []
    for i, (t, o, m) in enumerate(zip(r.probe_targets, r.probe_outcomes, r.probe_measured)):
        target = "%.6f,%.6f,%.6f" % tuple(t)
        rest = "surface,%.6f,%.6f,%.6f" % tuple(m) if o == csfa.SURFACE else "boundary,,,"
        rows.append(f"{i},{target},{rest}")
    return rows


@pytest.fixture(scope="module")
def plate():
    return csfa.make_piece("flat_plate")


@pytest.fixture(scope="module")
def plate_scan(plate):
    return csfa.scan(plate, step=3, kappa=0)


def test_pieces_and_mesh_arrays(plate):
    assert "flat_plate" in csfa.pieces() and "bowl" in csfa.pieces()
    info = csfa.piece_info("flat_plate")
    assert info["name"] == "flat_plate" and info["default_step"] > 0
    v, f = plate.vertices, plate.faces
    assert v.dtype == np.float64 and v.shape[1] == 3 and v.shape[0] > 3
    assert f.dtype == np.uint32 and f.shape[1] == 3 and f.max() < len(v)
    assert plate.area == pytest.approx(200 * 200)
    again = csfa.Mesh(v, f)
    assert np.array_equal(again.vertices, v) and np.array_equal(again.faces, f)


def test_load_mesh(tmp_path):
    stl = tmp_path / "tri.stl"
    stl.write_text("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                   "endloop\nendfacet\nendsolid t\n")
    mesh = csfa.load_mesh(str(stl), scale=10.0)
    assert sorted(map(tuple, mesh.vertices.tolist())) == [(0, 0, 0), (0, 10, 0), (10, 0, 0)]
    with pytest.raises(csfa.Error, match="missing.stl"):
        csfa.load_mesh(str(tmp_path / "missing.stl"))
    with pytest.raises(csfa.ParameterError, match="^scale: must be a finite number > 0, got 0$") as e:
        csfa.load_mesh(str(stl), scale=0)
    assert e.value.option == "scale"
    with pytest.raises(csfa.Error, match="coordinates up to 1e\\+300 mm.*another unit"):
        csfa.load_mesh(str(stl), scale=1e300)


def test_a_part_in_metres_and_a_part_in_the_rim_band(plate):
    # A 0.1 m plate read as mm is 0.14 mm across: less than one step, and said so.
    metres = csfa.Mesh(plate.vertices / 2000.0, plate.faces)
    for call in (lambda: csfa.scan(metres, 3, online=True), lambda: csfa.evaluate(metres, [[0, 0, 0]], step=3)):
        with pytest.raises(csfa.Error, match=r"less than one step \(3 mm\).*scale="):
            call()
    # A strip 100 x 8 mm: every sample within 5 mm of an edge, so coverage counts none and is None.
    v = np.array([[0, 0, 0], [100, 0, 0], [100, 8, 0], [0, 8, 0]], dtype=float)
    strip = csfa.Mesh(v, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32))
    with pytest.warns(RuntimeWarning, match="within the rim band"):
        m = csfa.evaluate(strip, [[50, 4, 0]], step=3)
    assert m["coverage"] is None and m["largest_gap_mm"] is None
    assert m["rim_samples_excluded"] == m["ground_truth_samples"] and 0 < m["coverage_raw"] < 0.2


@needs_cli
def test_scan_equals_cli_files(tmp_path, plate_scan):
    out = cli_scan(tmp_path, "--piece", "flat_plate", "--step", "3", "--kappa", "0")
    r = plate_scan
    assert len(r.points) > 1000
    assert ply_rows(out / "points.ply") == fixed(r.points, r.normals)
    assert (out / "path.csv").read_text().splitlines()[1:] == path_rows(r)
    assert r.metrics == json.loads((out / "metrics.json").read_text())
    run = json.loads((out / "run.json").read_text())
    assert r.leaf_width == run["configuration"]["leaf_width_mm"]
    assert r.leaf_source == run["configuration"]["leaf_width_source"]


@needs_cli
def test_raster_equals_cli_raster(tmp_path, plate):
    scan = cli_scan(tmp_path, "--piece", "flat_plate", "--step", "3", "--kappa", "0")
    out = tmp_path / "raster"
    subprocess.run([CLI, "raster", "--quiet", "--scan", str(scan), "--piece", "flat_plate", "--out", str(out)],
                   check=True, stdout=subprocess.DEVNULL)
    rows = ply_rows(scan / "points.ply")
    cloud = np.array([[float(x) for x in row.split()] for row in rows])
    r = csfa.raster(cloud[:, :3], cloud[:, 3:], 3.0, mesh=plate)
    lines = (out / "raster.csv").read_text().splitlines()[1:]
    assert ["%.6f,%.6f,%.6f,%.6f,%.6f,%.6f" % tuple(p) for p in np.hstack([r["points"], r["normals"]])] == lines
    written = json.loads((out / "raster.json").read_text())
    for key, value in r["metrics"].items():
        assert written[key] == value, key
    assert r["segments"].shape == (written["segments"], 3)
    assert r["segments"][:, 1].sum() == written["waypoints"]
    with pytest.raises(csfa.ParameterError) as e:
        csfa.raster(cloud[:, :3], cloud[:, 3:], 3.0, prefer=[0, 0, 0])
    assert e.value.option == "prefer"
    with pytest.raises(csfa.Error, match="normals"):
        csfa.raster(cloud[:, :3], cloud[:5, 3:], 3.0)
    for bad in (dict(prefer="1,0,0"), dict(prefer=1.0), dict(mesh="flat_plate")):
        with pytest.raises(TypeError, match=next(iter(bad))):
            csfa.raster(cloud[:, :3], cloud[:, 3:], 3.0, **bad)


@needs_cli
def test_versions_are_the_clis(tmp_path):
    out = cli_scan(tmp_path, "--piece", "flat_plate", "--step", "20", "--kappa", "0")
    assert csfa.versions == json.loads((out / "run.json").read_text())["versions"]
    assert csfa.__version__ == csfa.versions["csfa"]
    line = subprocess.run([CLI, "--version"], capture_output=True, text=True, check=True).stdout
    assert line.startswith("csfa " + csfa.__version__ + " (CGAL " + csfa.versions["CGAL"] + ", ")


@needs_cli
def test_robot_scan_equals_cli(tmp_path, plate):
    base = ",".join(str(x) for x in ROBOT["base"])
    out = cli_scan(tmp_path, "--piece", "flat_plate", "--step", "6", "--kappa", "0", "--robot", "ur10e", "--base", base)
    r = csfa.scan(plate, 6, kappa=0, **ROBOT)
    assert r.metrics == json.loads((out / "metrics.json").read_text())
    assert r.metrics["robot"]["reachable"] > 0
    joints = np.loadtxt(out / "joints.csv", delimiter=",", skiprows=1, usecols=range(3, 9), dtype=str)
    assert r.robot_joints.shape == (len(joints), 6)
    assert ["%.9f" % (q + 0.0) for q in r.robot_joints.ravel()] == list(joints.ravel())
    assert csfa.scan(plate, 6, kappa=0).robot_joints is None


@needs_cli
def test_evaluate_equals_cli_eval(tmp_path, plate, plate_scan):
    out = cli_scan(tmp_path, "--piece", "flat_plate", "--step", "3", "--kappa", "0")
    cli = subprocess.run([CLI, "eval", "--piece", "flat_plate", "--points", str(out / "points.ply"),
                          "--step", "3"], check=True, capture_output=True, text=True)
    points = np.array([[float(x) for x in row.split()[:3]] for row in ply_rows(out / "points.ply")])
    assert csfa.evaluate(plate, points, step=3) == json.loads(cli.stdout)
    assert csfa.evaluate(plate, points[:10], step=3)["coverage"] < 0.1


def test_option_forms_agree(plate):
    as_numbers = csfa.scan(plate, step=4, kappa=0, start=[10, -20, 0], reach=np.array([-150, -150, -50, 150, 150, 50]))
    as_text = csfa.scan(plate, step="4", kappa="0", start="10,-20,0", reach="-150,-150,-50,150,150,50")
    assert np.array_equal(as_numbers.points, as_text.points)
    assert as_numbers.start_point == pytest.approx([10, -20, 0])
    assert len(as_numbers.points) != len(csfa.scan(plate, step=4, kappa=0, reach=[-50, -50, -50, 50, 50, 50]).points)
    online = csfa.scan(plate, step=4, online=True)
    assert online.leaf_source.startswith("online")
    assert csfa.scan(plate, step=4, online=False, leaf=None, kappa=0).leaf_source == csfa.scan(plate, 4, kappa=0).leaf_source
    with pytest.raises(csfa.ParameterError, match="^kappa: "):
        csfa.scan(plate, 4, kappa=None)  # None is the default: no curvature given


def test_every_cli_option_is_a_keyword(plate):
    doc = csfa.scan.__doc__
    for key in ["step", "kappa", "leaf", "auto_leaf", "online", "start", "sensor", "noise", "seed",
                "robot", "base", "motion_limit", "joint_weights", "joint_max"]:
        assert f"\n  {key}" in doc, key
    with pytest.raises(TypeError) as e:
        csfa.scan(plate, 3, kapa=0)
    assert "'kapa'" in str(e.value) and "kappa" in str(e.value) and "joint_weights" in str(e.value)


@needs_cli
@pytest.mark.parametrize("key,value,flag", [
    ("step", -1, "-1"), ("kappa", "abc", "abc"), ("start", [1, 2], "1,2"), ("alias_rule", "greedy", "greedy"), ("probe_budget", -3, "-3"), ("base", [1, 2, 3], "1,2,3"),
])
def test_errors_name_the_option_with_the_cli_message(key, value, flag, plate, tmp_path):
    given = {key: value} if key == "kappa" else {key: value, "kappa": 0}
    with pytest.raises(csfa.ParameterError) as e:
        csfa.scan(plate, **given)
    assert isinstance(e.value, ValueError) and isinstance(e.value, csfa.Error)
    assert e.value.option == key
    assert str(e.value) == f"{key}: {e.value.detail}"
    cli_flag = "--" + key.replace("_", "-")
    kappa = [] if key == "kappa" else ["--kappa", "0"]
    assert cli_error(tmp_path, "--piece", "flat_plate", *kappa, f"{cli_flag}={flag}") == f"csfa: error: {cli_flag}: {e.value.detail}"


@needs_cli
def test_errors_without_an_option_key_keep_the_cli_message(plate, tmp_path):
    # The sensor models spell their flag in the message instead of naming the key.
    with pytest.raises(csfa.ParameterError) as e:
        csfa.scan(plate, kappa=0, sensor="laser")
    assert e.value.option == "" and "laser" in str(e.value)
    assert cli_error(tmp_path, "--piece", "flat_plate", "--kappa", "0", "--sensor", "laser") == f"csfa: error: {e.value}"


def test_wrong_python_types_are_refused(plate):
    with pytest.raises(csfa.ParameterError, match="^online: "):
        csfa.scan(plate, kappa=0, online="yes")
    with pytest.raises(csfa.ParameterError, match="^step: "):
        csfa.scan(plate, kappa=0, step={"d": 3})
    assert csfa.scan(plate, 6, online=np.bool_(True), evaluate=False).leaf_source.startswith("online")
    with pytest.raises(csfa.Error):
        csfa.make_piece("no_such_piece")


def test_non_finite_arrays_are_refused_as_the_cli_refuses_them(plate, plate_scan):
    # A NaN passes every distance test unseen: evaluate() gave coverage 0 and no gap for it.
    bad = np.array([[0.0, 0.0, 0.0], [np.nan, 1.0, 0.0]])
    with pytest.raises(csfa.Error, match=r"^points: non-finite coordinate \(NaN or infinity\) at row 1: \(nan, 1, 0\)$"):
        csfa.evaluate(plate, bad, step=3)
    normals = np.array(plate_scan.normals)
    normals[5] = [0.0, np.inf, 1.0]
    with pytest.raises(csfa.Error, match="^normals: non-finite coordinate"):
        csfa.raster(plate_scan.points, normals, 3.0)
    with pytest.raises(csfa.Error, match="^vertices: non-finite coordinate"):
        csfa.Mesh(bad, np.array([[0, 1, 0]]))


def test_evaluate_errors_name_the_key(plate):
    for kwargs, key in [({"step": 0}, "step"), ({"step": 3, "rim_band": 200}, "rim_band"),
                        ({"step": 3, "samples": 10}, "samples")]:
        with pytest.raises(csfa.ParameterError, match=f"^{key}: must be") as e:
            csfa.evaluate(plate, [[0.0, 0.0, 0.0]], **kwargs)
        assert e.value.option == key


def test_same_inputs_same_outputs(plate):
    a = csfa.scan(plate, 5, kappa=0, noise=0.05, seed=7)
    b = csfa.scan(plate, 5, kappa=0, noise=0.05, seed=7)
    assert np.array_equal(a.points, b.points) and a.metrics == b.metrics
    assert not np.array_equal(a.points, csfa.scan(plate, 5, kappa=0, noise=0.05, seed=8).points)


def test_scan_releases_the_gil():
    bowl = csfa.make_piece("bowl")
    # A scan long enough to see a held GIL: the step shrinks until one takes over 0.2 s here.
    for step in (2.0, 1.0, 0.7, 0.5):
        t0 = time.monotonic()
        csfa.scan(bowl, step, online=True, evaluate=False)
        alone = time.monotonic() - t0
        if alone > 0.2:
            break
    assert alone > 0.2, "the scan is too short to show the GIL"
    done = threading.Event()
    worker = threading.Thread(target=lambda: (csfa.scan(bowl, step, online=True, evaluate=False), done.set()))
    ticks = []
    worker.start()
    while not done.is_set():
        ticks.append(time.monotonic())
        time.sleep(0.001)
    worker.join()
    # Holding the GIL would stop this loop for the whole scan.
    assert len(ticks) > 20
    assert max(np.diff(ticks)) < alone / 2


def test_arrays_are_views_of_the_result(plate_scan):
    r = plate_scan
    p = r.points
    assert not p.flags.owndata and not p.flags.writeable and p.flags.c_contiguous
    assert p.__array_interface__["data"][0] == r.points.__array_interface__["data"][0]
    assert p.dtype == np.float64 and r.normals.shape == p.shape
    t = r.probe_targets
    # Rebuilt from the compact probe records on every read: a copy, the same each time.
    assert t.dtype == np.float64 and t.shape == (len(r.probe_outcomes), 3)
    assert np.array_equal(t, r.probe_targets) and np.array_equal(r.probe_origins, r.probe_origins)
    assert set(np.unique(r.probe_outcomes)) <= {csfa.SURFACE, csfa.BOUNDARY}
    assert (r.probe_outcomes == csfa.BOUNDARY).sum() == r.metrics["boundary_probes"]
    assert np.allclose(np.linalg.norm(r.normals, axis=1), 1.0)
    with pytest.raises(ValueError):
        p[0, 0] = 1.0


def test_views_keep_the_result_alive(plate):
    points = csfa.scan(plate, 6, kappa=0, evaluate=False).points
    expected = points.copy()
    gc.collect()
    csfa.scan(plate, 4, kappa=0, evaluate=False)  # reuses freed memory if the first result were gone
    assert np.array_equal(points, expected)


def test_parallel_scans_equal_serial_ones():
    pieces = [("bowl", 2), ("torus", 3), ("saddle", 3)]
    meshes = {name: csfa.make_piece(name) for name, _ in pieces}
    serial = [csfa.scan(meshes[name], step, online=True, evaluate=False) for name, step in pieces]
    results = [None] * len(pieces)

    def run(i, name, step):
        results[i] = csfa.scan(meshes[name], step, online=True, evaluate=False)

    threads = [threading.Thread(target=run, args=(i, *p)) for i, p in enumerate(pieces)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(serial, results):
        assert np.array_equal(a.points, b.points) and np.array_equal(a.probe_outcomes, b.probe_outcomes)
