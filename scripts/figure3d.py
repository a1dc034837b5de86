#!/usr/bin/python3
"""3D figure of one `csfa scan` folder in the paper's style: the part shaded grey, the discovered points in
blue, the probe path in yellow and the boundary probes (no data) in red, from a chosen camera, rendered
off-screen to PNG with VTK.

usage: figure3d.py SCAN_DIR OUT.png [--mesh FILE | --piece NAME] [--camera iso|top|front|side|AZ,EL]
                   [--size W,H] [--title TEXT] [--panel2d] [--csfa build/bin/csfa]
  --mesh / --piece   the part (default: what the scan's run.json names; a piece is exported with
                     `csfa mesh NAME`). Without a part, only points, path and probes are drawn.
  --camera           a preset or azimuth,elevation in degrees about +z (0,90 = top); orthographic,
                     framed on the part and the probes
  --panel2d          add a 2D panel beside the render: the points seen along the camera axis coloured
                     by discovery order, which shows in which order CSFA covered the part (where the
                     missed regions were picked up at the end) -- what a still 3D view cannot.
VTK (Debian python3-vtk9) renders through an X display; without one ($DISPLAY unset) the script runs
itself again under `xvfb-run -a` (Debian xvfb). Runs on Debian's /usr/bin/python3; callers take PYTHON=.
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

COLOURS = {"part": (0.78, 0.78, 0.78), "points": (0.10, 0.25, 0.95), "path": (1.0, 0.85, 0.0),
           "boundary": (0.9, 0.05, 0.05), "background": (1.0, 1.0, 1.0)}
PRESETS = {"iso": (-45.0, 35.0), "top": (0.0, 90.0), "front": (0.0, 0.0), "side": (90.0, 0.0)}


def fail(message):
    print("figure3d.py: " + message, file=sys.stderr)
    sys.exit(2)


def read_points(path):
    """N x 6 array (x y z nx ny nz) of a csfa points.ply (ASCII)."""
    try:
        with open(path, "rb") as f:
            header = []
            while True:
                line = f.readline()
                if not line:
                    fail(f"{path}: PLY header has no end_header")
                header.append(line.decode("ascii", "replace").strip())
                if header[-1] == "end_header":
                    break
            if "format ascii 1.0" not in header:
                fail(f"{path}: only ASCII PLY written by csfa is supported")
            count = next(int(h.split()[2]) for h in header if h.startswith("element vertex"))
            data = np.loadtxt(f, max_rows=count, ndmin=2) if count else np.zeros((0, 6))
    except (OSError, ValueError, StopIteration, IndexError) as e:
        fail(f"{path}: {e}")
    if data.shape[1] < 3:
        fail(f"{path}: vertices lack x y z")
    if data.shape[1] < 6:
        data = np.hstack([data[:, :3], np.zeros((len(data), 3))])
    return data[:, :6]


def read_path(path):
    """Probe targets (M x 3) and a mask of boundary probes, from path.csv; empty if there is none."""
    if not os.path.exists(path):
        return np.zeros((0, 3)), np.zeros(0, dtype=bool)
    targets, boundary = [], []
    try:
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                targets.append((float(row["target_x"]), float(row["target_y"]), float(row["target_z"])))
                boundary.append(row["result"] == "boundary")
    except (OSError, KeyError, ValueError, TypeError) as e:
        fail(f"{path}: malformed ({e})")
    return np.array(targets).reshape(-1, 3), np.array(boundary, dtype=bool)


def part_file(args, scan_dir, tmp):
    """Path of the part's mesh file, or None; a piece is exported with `csfa mesh`."""
    piece, mesh = args.piece, args.mesh
    if not piece and not mesh:
        try:
            named = json.load(open(os.path.join(scan_dir, "run.json"))).get("mesh", "")
        except (OSError, ValueError):
            named = ""
        if named.startswith("piece:"):
            piece = named[len("piece:"):]
        elif named:
            mesh = next((p for p in (named, os.path.join(scan_dir, named)) if os.path.exists(p)), None)
    if mesh:
        if not os.path.exists(mesh):
            fail(f"{mesh}: no such mesh file")
        return mesh
    if piece:
        out = os.path.join(tmp, piece + ".stl")
        r = subprocess.run([args.csfa, "mesh", piece, "--out", out], stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            fail(r.stderr.strip().splitlines()[-1] if r.stderr.strip() else f"csfa mesh {piece} failed")
        return out
    return None


def camera_angles(text):
    if text in PRESETS:
        return PRESETS[text]
    try:
        az, el = (float(v) for v in text.split(","))
    except ValueError:
        fail(f"--camera: '{text}' is neither a preset ({', '.join(PRESETS)}) nor AZ,EL in degrees")
    return az, el


def parse_size(text):
    try:
        w, h = (int(v) for v in text.split(","))
        if w < 16 or h < 16 or w > 8192 or h > 8192:
            raise ValueError
    except ValueError:
        fail(f"--size: '{text}' is not W,H in pixels (16-8192)")
    return w, h


def view_basis(az_deg, el_deg):
    """Unit vectors: from the target towards the camera, screen right and screen up."""
    az, el = math.radians(az_deg), math.radians(el_deg)
    back = np.array([math.cos(el) * math.sin(az), -math.cos(el) * math.cos(az), math.sin(el)])
    up_hint = np.array([0.0, 0.0, 1.0]) if abs(el_deg) < 89.0 else np.array([-math.sin(az), math.cos(az), 0.0])
    right = np.cross(up_hint, back)
    right /= np.linalg.norm(right)
    return back, right, np.cross(back, right)


def polydata_of_points(vtk, xyz):
    points = vtk.vtkPoints()
    for p in xyz:
        points.InsertNextPoint(*p)
    poly = vtk.vtkPolyData()
    poly.SetPoints(points)
    glyphs = vtk.vtkVertexGlyphFilter()
    glyphs.SetInputData(poly)
    glyphs.Update()
    return glyphs.GetOutput()


def actor(vtk, poly, colour, **prop):
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputData(poly)
    a = vtk.vtkActor()
    a.SetMapper(mapper)
    a.GetProperty().SetColor(*colour)
    for name, value in prop.items():
        getattr(a.GetProperty(), "Set" + name)(value)
    return a, mapper


def part_actor(vtk, path):
    ext = os.path.splitext(path)[1].lower()
    readers = {".stl": vtk.vtkSTLReader, ".ply": vtk.vtkPLYReader, ".obj": vtk.vtkOBJReader}
    if ext not in readers:
        fail(f"{path}: figure3d.py reads STL, PLY and OBJ parts")
    reader = readers[ext]()
    reader.SetFileName(path)
    normals = vtk.vtkPolyDataNormals()
    normals.SetInputConnection(reader.GetOutputPort())
    normals.SetFeatureAngle(60.0)
    normals.Update()
    if normals.GetOutput().GetNumberOfCells() == 0:
        fail(f"{path}: no faces read")
    a, mapper = actor(vtk, normals.GetOutput(), COLOURS["part"], Ambient=0.25, Diffuse=0.8)
    # Pushed back in depth so that points and path lying on the surface stay visible.
    mapper.SetResolveCoincidentTopologyToPolygonOffset()
    mapper.SetRelativeCoincidentTopologyPolygonOffsetParameters(4.0, 400.0)
    a.GetProperty().BackfaceCullingOff()
    return a, np.array(normals.GetOutput().GetBounds()).reshape(3, 2).T


def render(scan, part, angles, size, step):
    """RGB image (H x W x 3, uint8) of the scene; also the camera basis and pixels per mm."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy

    points, targets, boundary = scan
    renderer = vtk.vtkRenderer()
    renderer.SetBackground(*COLOURS["background"])
    corners = [points[:, :3], targets]
    if part:
        a, bounds = part_actor(vtk, part)
        renderer.AddActor(a)
        corners.append(bounds)
    everything = np.vstack([c for c in corners if len(c)] or [np.zeros((1, 3))])
    lo, hi = everything.min(axis=0), everything.max(axis=0)
    centre, radius = (lo + hi) / 2, max(np.linalg.norm(hi - lo) / 2, 1e-3)
    back, right, up = view_basis(*angles)
    box = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]) - centre
    half = 0.55 * max(np.ptp(box @ up), np.ptp(box @ right) * size[1] / size[0], 1e-3)
    px_per_mm = size[1] / (2 * half)
    d = step or radius / 100
    # Points are drawn a fifth of a step off the surface along their normals (towards the sensor side).
    lifted = points[:, :3] + 0.2 * d * points[:, 3:6]
    if len(lifted):
        a, _ = actor(vtk, polydata_of_points(vtk, lifted), COLOURS["points"],
                     PointSize=float(np.clip(0.6 * d * px_per_mm, 2, 14)), RenderPointsAsSpheres=True)
        renderer.AddActor(a)
    if len(targets) > 1:
        line = vtk.vtkPolyLineSource()
        line.SetNumberOfPoints(len(targets))
        for i, p in enumerate(targets + 0.3 * d * back):
            line.SetPoint(i, *p)
        line.Update()
        a, _ = actor(vtk, line.GetOutput(), COLOURS["path"], LineWidth=max(1.0, size[1] / 800))
        renderer.AddActor(a)
    if boundary.any():
        a, _ = actor(vtk, polydata_of_points(vtk, targets[boundary] + 0.4 * d * back), COLOURS["boundary"],
                     PointSize=float(np.clip(0.9 * d * px_per_mm, 3, 18)), RenderPointsAsSpheres=True)
        renderer.AddActor(a)
    camera = renderer.GetActiveCamera()
    camera.ParallelProjectionOn()
    camera.SetFocalPoint(*centre)
    camera.SetPosition(*(centre + 4 * radius * back))
    camera.SetViewUp(*up)
    camera.SetParallelScale(half)
    camera.SetClippingRange(radius * 0.5, radius * 8)
    light = vtk.vtkLight()
    light.SetLightTypeToHeadlight()
    renderer.AddLight(light)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetMultiSamples(0)
    window.AddRenderer(renderer)
    window.SetSize(*size)
    window.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(window)
    grab.ReadFrontBufferOff()
    grab.Update()
    image = grab.GetOutput()
    w, h, _ = image.GetDimensions()
    rgb = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3]
    return rgb, (back, right, up), centre


def compose(rgb, scan, basis, centre, args, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    points = scan[0]
    h, w = rgb.shape[:2]
    panels = 2 if args.panel2d else 1
    fig = plt.figure(figsize=(w * panels / 100, h / 100 + (0.4 if args.title else 0)), dpi=100)
    ax = fig.add_axes([0, 0, 1 / panels, h / (h + (40 if args.title else 0))])
    ax.imshow(rgb, interpolation="nearest")
    ax.axis("off")
    if args.panel2d:
        back, right, up = basis
        # Only points whose normal faces the camera: on a closed part the far side would overlay the near.
        facing = points[:, 3:6] @ back > 0 if np.abs(points[:, 3:6]).sum() > 0 else np.ones(len(points), bool)
        order = np.arange(len(points))[facing]
        rel = points[facing, :3] - centre
        ax2 = fig.add_axes([0.5 + 0.06, 0.1, 0.36, 0.8 * h / (h + (40 if args.title else 0))])
        sc = ax2.scatter(rel @ right, rel @ up, c=order, s=2.0, cmap="viridis", linewidths=0,
                         vmin=0, vmax=max(len(points) - 1, 1))
        ax2.set_aspect("equal")
        ax2.set_xlabel("mm (screen right)")
        ax2.set_ylabel("mm (screen up)")
        ax2.set_title("discovery order of the points facing this view", fontsize=10)
        fig.colorbar(sc, ax=ax2, fraction=0.046, pad=0.04, label="point index")
    if args.title:
        fig.suptitle(args.title, fontsize=11, y=0.995)
    fig.savefig(out, dpi=100, metadata={"Software": None})
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scan_dir")
    parser.add_argument("out_png")
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--mesh", help="part mesh file (STL, PLY, OBJ; mm)")
    source.add_argument("--piece", help="a built-in test piece (see `csfa mesh --list`)")
    parser.add_argument("--camera", default="iso", help="iso, top, front, side, or AZ,EL in degrees")
    parser.add_argument("--size", default="1000,750", help="render size W,H in pixels")
    parser.add_argument("--title")
    parser.add_argument("--panel2d", action="store_true", help="add the discovery-order panel")
    parser.add_argument("--csfa", default=os.environ.get("CSFA", "build/bin/csfa"), help="csfa binary")
    args = parser.parse_args()
    if not os.environ.get("DISPLAY"):
        if os.environ.get("CSFA_FIGURE3D_XVFB") or not shutil.which("xvfb-run"):
            fail("no X display for VTK: install Debian's xvfb or set DISPLAY")
        os.environ["CSFA_FIGURE3D_XVFB"] = "1"
        os.execvp("xvfb-run", ["xvfb-run", "-a", sys.executable] + sys.argv)
    if not os.path.isfile(os.path.join(args.scan_dir, "points.ply")):
        fail(f"{args.scan_dir}: no points.ply (not a csfa scan folder)")
    angles, size = camera_angles(args.camera), parse_size(args.size)
    points = read_points(os.path.join(args.scan_dir, "points.ply"))
    targets, boundary = read_path(os.path.join(args.scan_dir, "path.csv"))
    try:
        step = json.load(open(os.path.join(args.scan_dir, "run.json")))["configuration"]["step_mm"]
    except (OSError, ValueError, KeyError, TypeError):
        step = None
    out_dir = os.path.dirname(os.path.abspath(args.out_png))
    if not os.access(out_dir, os.W_OK):
        fail(f"{args.out_png}: cannot write there")
    with tempfile.TemporaryDirectory() as tmp:
        part = part_file(args, args.scan_dir, tmp)
        scan = (points, targets, boundary)
        rgb, basis, centre = render(scan, part, angles, size, step)
    compose(rgb, scan, basis, centre, args, args.out_png)


if __name__ == "__main__":
    main()
