// The Python module `csfa` (README, "Python"): the test pieces, mesh loading, the simulated scan with
// the CLI's options and metrics.json as a dict, and coverage evaluation. Scan options come from the
// describeFields lists through the CLI's own OptionBinder (python/scan_options.h), so a keyword argument
// accepts what the flag accepts and fails with the same message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>

#include "csfa/error.h"
#include "csfa/io/versions.h"
#include "csfa/mesh/load.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/metrics/coverage.h"
#include "csfa/planner/raster_path.h"
#include "csfa/scan/simulated_scan.h"
#include "part_size.h"
#include "raster_metrics.h"
#include "scan_metrics.h"
#include "scan_options.h"

namespace py = pybind11;

namespace csfa::python {
namespace {

// How a Python user converts a mesh to mm (cli::checkPartSize).
const char* const kScaleHint = "load_mesh(path, scale=...) converts to mm (1000 from m, 25.4 from in)";

// A RuntimeWarning (csfa's one-line warnings); an error when the warnings filter makes it one.
void warn(const std::string& message) {
  if (PyErr_WarnEx(PyExc_RuntimeWarning, message.c_str(), 1) < 0) throw py::error_already_set();
}

// A scan and what its metrics need; the NumPy arrays of a result are views into `scan`.
struct ScanHandle {
  SimulatedScan scan;
  double step = 0.0;
  bool evaluate = true;
};

// A read-only view of `rows` x `cols` values of T at `data`, rows `rowStride` bytes apart (a field of a
// struct array), kept alive by `owner`. cols == 0 gives a vector.
template <class T>
py::array view(const T* data, std::size_t rows, std::size_t cols, std::size_t rowStride, py::handle owner) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(rows)},
      strides{static_cast<py::ssize_t>(rowStride)};
  if (cols > 0) {
    shape.push_back(static_cast<py::ssize_t>(cols));
    strides.push_back(sizeof(T));
  }
  static const T empty{};
  py::array a(py::dtype::of<T>(), shape, strides, rows > 0 ? data : &empty, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array rows3(const std::vector<Eigen::Vector3d>& v, py::handle owner) {
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
  return view(v.empty() ? nullptr : v.front().data(), v.size(), 3, sizeof(Eigen::Vector3d), owner);
}

// A field of every probe record, copied into a new array (the records are stored compactly, see
// ProbeList, and rebuilt on reading; cols 0 = one value per probe).
template <class Field>
py::array probeField(const ScanResult& scan, Field field, std::size_t cols) {
  using T = std::remove_cv_t<std::remove_pointer_t<decltype(field(std::declval<const ProbeRecord&>()))>>;
  const std::size_t n = scan.probeCount(), width = cols == 0 ? 1 : cols;
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(n)};
  if (cols != 0) shape.push_back(static_cast<py::ssize_t>(cols));
  py::array_t<T> out(shape);
  T* at = out.mutable_data();
  for (const ProbeRecord& p : scan.probeRecords()) {
    const T* v = field(p);
    std::copy(v, v + width, at);
    at += width;
  }
  return out;
}

py::object jsonToPython(const nlohmann::json& j) {
  // Through the text, so that the dict equals json.load() of the file the CLI writes (NaN as None).
  return py::module_::import("json").attr("loads")(j.dump());
}

std::vector<Eigen::Vector3d> pointsFrom(const py::handle& points, const std::string& name = "points") {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
  if (!a || a.ndim() != 2 || a.shape(1) != 3) throw InputError(name + ": expected an N x 3 array of numbers");
  std::vector<Eigen::Vector3d> out(static_cast<std::size_t>(a.shape(0)));
  const double* p = a.data();
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    // As the CLI's readers refuse a non-finite coordinate in a file (a NaN would pass every distance
    // test unseen: coverage 0 and no gap, not an error).
    if (!out[i].allFinite())
      throw InputError(name + ": non-finite coordinate (NaN or infinity) at row " + std::to_string(i) +
                       ": (" + formatNumber(out[i].x()) + ", " + formatNumber(out[i].y()) + ", " +
                       formatNumber(out[i].z()) + ")");
  }
  return out;
}

TriangleMesh meshFrom(const py::handle& vertices, const py::handle& faces) {
  TriangleMesh mesh;
  mesh.vertices = pointsFrom(vertices, "vertices");
  const auto f = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(faces);
  if (!f || f.ndim() != 2 || f.shape(1) != 3)
    throw InputError("faces: expected an F x 3 array of vertex indices");
  mesh.faces.resize(static_cast<std::size_t>(f.shape(0)));
  for (std::size_t i = 0; i < mesh.faces.size(); ++i)
    for (std::size_t k = 0; k < 3; ++k) {
      const std::int64_t index = f.data()[3 * i + k];
      if (index < 0 || static_cast<std::size_t>(index) >= mesh.vertices.size())
        throw InputError("faces: vertex index " + std::to_string(index) + " out of range");
      mesh.faces[i][k] = static_cast<std::uint32_t>(index);
    }
  return validateMesh(std::move(mesh), "mesh").mesh;
}

std::unique_ptr<ScanHandle> scan(const TriangleMesh& mesh, const py::object& step, bool evaluate,
                                 const py::kwargs& kwargs) {
  py::dict options(kwargs);
  if (!step.is_none()) options["step"] = step;
  auto handle = std::make_unique<ScanHandle>();
  SimulatedScanOptions o = scanOptions(options, "scan");
  o.evaluate = evaluate;
  cli::checkPartSize(mesh, o.step, "mesh", kScaleHint);
  {
    py::gil_scoped_release release;
    handle->scan = simulateScan(mesh, o);
  }
  handle->step = o.step;
  handle->evaluate = evaluate;
  // The scan's rim band is the beam radius (scan/simulated_scan.h).
  if (evaluate)
    if (const auto w = cli::coverageWarning(handle->scan.coverage, o.sensor.beams.beamRadius)) warn(*w);
  return handle;
}

py::dict evaluate(const TriangleMesh& mesh, const py::handle& points, double step, double rimBand,
                  std::size_t samples, std::uint64_t seed) {
  const std::vector<Eigen::Vector3d> cloud = pointsFrom(points);
  const CoverageOptions options{step, rimBand, samples, seed};
  validate(options);
  cli::checkPartSize(mesh, step, "mesh", kScaleHint);
  CoverageReport report;
  {
    py::gil_scoped_release release;
    report = evaluateCoverage(mesh, cloud, options);
  }
  if (const auto w = cli::coverageWarning(report, rimBand)) warn(*w);
  nlohmann::json j = cli::toJson(report);
  j["step_mm"] = step;
  return jsonToPython(j);
}

// N x 3 float64 copy of `v`.
py::array_t<double> arrayOf(const std::vector<Eigen::Vector3d>& v) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  double* at = out.mutable_data();
  for (const Eigen::Vector3d& p : v) at = std::copy(p.data(), p.data() + 3, at);
  return out;
}

// What `csfa raster` writes, from arrays: the waypoints, their normals, the row segments and
// raster.json's figures (the same keys and values; coverage with a mesh).
py::dict raster(const py::handle& points, const py::handle& normals, double spacing, const py::object& prefer,
                const py::object& mesh) {
  const std::vector<Eigen::Vector3d> p = pointsFrom(points), n = pointsFrom(normals, "normals");
  RasterOptions o;
  o.spacing = spacing;
  if (!prefer.is_none()) {
    std::vector<double> v;
    try {
      if (py::isinstance<py::str>(prefer)) throw py::cast_error();
      v = prefer.cast<std::vector<double>>();
    } catch (const py::cast_error&) {
      throw py::type_error("raster(): prefer must be a sequence of 3 numbers [dx, dy, dz]");
    }
    if (v.size() != 3) throw ParameterError("prefer", "expected 3 numbers DX, DY, DZ");
    o.prefer = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  if (!mesh.is_none() && !py::isinstance<TriangleMesh>(mesh))
    throw py::type_error("raster(): mesh must be a csfa.Mesh (csfa.make_piece, csfa.load_mesh) or None");
  const TriangleMesh* part = mesh.is_none() ? nullptr : &mesh.cast<const TriangleMesh&>();
  RasterPath r;
  std::optional<CoverageReport> coverage;
  {
    py::gil_scoped_release release;
    r = rasterPath(p, n, o);
    if (part) {
      CoverageOptions co;
      co.step = spacing;
      coverage = evaluateCoverage(*part, r.points, co);
    }
  }
  py::array_t<std::int64_t> segments({static_cast<py::ssize_t>(r.segments.size()), py::ssize_t{3}});
  std::int64_t* at = segments.mutable_data();
  for (const RasterSegment& seg : r.segments) {
    *at++ = static_cast<std::int64_t>(seg.first);
    *at++ = static_cast<std::int64_t>(seg.count);
    *at++ = static_cast<std::int64_t>(seg.row);
  }
  py::dict out;
  out["points"] = arrayOf(r.points);
  out["normals"] = arrayOf(r.normals);
  out["segments"] = segments;
  out["metrics"] = jsonToPython(cli::rasterMetricsJson(r, p.size(), spacing, coverage));
  return out;
}

py::dict pieceInfo(const std::string& name) {
  const meshes::PieceInfo& p = meshes::pieceInfo(name);
  py::dict d;
  d["name"] = p.name;
  d["description"] = p.description;
  d["kappa_max"] = p.kappaMax;
  d["default_step"] = p.defaultStep;
  return d;
}

}  // namespace

void bindMesh(py::module_& m) {
  py::class_<TriangleMesh>(m, "Mesh", "A validated triangle mesh, mm; vertices and faces are read-only views")
      .def(py::init(&meshFrom), py::arg("vertices"), py::arg("faces"))
      .def_property_readonly(
          "vertices", [](py::object self) { return rows3(self.cast<const TriangleMesh&>().vertices, self); })
      .def_property_readonly("faces",
                             [](py::object self) {
                               const auto& f = self.cast<const TriangleMesh&>().faces;
                               static_assert(sizeof(f.front()) == 3 * sizeof(std::uint32_t));
                               return view(f.empty() ? nullptr : f.front().data(), f.size(), 3,
                                           sizeof(f.front()), self);
                             })
      .def_property_readonly(
          "area", [](const TriangleMesh& mesh) { return surfaceArea(mesh); }, "mm^2")
      .def("__repr__", [](const TriangleMesh& mesh) {
        return "<csfa.Mesh " + std::to_string(mesh.vertices.size()) + " vertices, " +
               std::to_string(mesh.faces.size()) + " faces>";
      });
}

void bindScanResult(py::module_& m) {
  py::class_<ScanHandle>(
      m, "ScanResult",
      "A simulated scan; points and normals are read-only views of its memory, the probe arrays copies")
      .def_property_readonly(
          "points",
          [](py::object self) { return rows3(self.cast<const ScanHandle&>().scan.scan.points, self); })
      .def_property_readonly(
          "normals",
          [](py::object self) { return rows3(self.cast<const ScanHandle&>().scan.scan.normals, self); })
      .def_property_readonly("probe_targets",
                             [](py::object self) {
                               return probeField(
                                   self.cast<const ScanHandle&>().scan.scan,
                                   [](const ProbeRecord& p) { return p.target.data(); }, 3);
                             })
      .def_property_readonly("probe_measured",
                             [](py::object self) {
                               return probeField(
                                   self.cast<const ScanHandle&>().scan.scan,
                                   [](const ProbeRecord& p) { return p.measured.data(); }, 3);
                             })
      .def_property_readonly("probe_origins",
                             [](py::object self) {
                               return probeField(
                                   self.cast<const ScanHandle&>().scan.scan,
                                   [](const ProbeRecord& p) { return p.pose.origin.data(); }, 3);
                             })
      .def_property_readonly("probe_axes",
                             [](py::object self) {
                               return probeField(
                                   self.cast<const ScanHandle&>().scan.scan,
                                   [](const ProbeRecord& p) { return p.pose.axis.data(); }, 3);
                             })
      .def_property_readonly(
          "probe_outcomes",
          [](py::object self) {
            static_assert(sizeof(ProbeOutcome) == sizeof(std::int32_t));
            return probeField(
                self.cast<const ScanHandle&>().scan.scan,
                [](const ProbeRecord& p) { return reinterpret_cast<const std::int32_t*>(&p.outcome); }, 0);
          },
          "csfa.SURFACE or csfa.BOUNDARY per probe")
      .def_property_readonly(
          "robot_joints",
          [](py::object self) -> py::object {
            const auto& s = self.cast<const ScanHandle&>().scan;
            if (!s.robot) return py::none();
            const auto& moves = s.robot->moves;
            return view(moves.empty() ? nullptr : moves.front().q.data(), moves.size(), 6, sizeof(RobotMove),
                        self);
          },
          "M x 6 joint configurations in execution order, rad (None without a robot)")
      .def_property_readonly(
          "metrics",
          [](const ScanHandle& h) { return jsonToPython(cli::metricsJson(h.scan, h.step, h.evaluate)); },
          "metrics.json of `csfa scan` as a dict")
      .def_property_readonly("leaf_width", [](const ScanHandle& h) { return h.scan.leafWidth; })
      .def_property_readonly("leaf_source", [](const ScanHandle& h) { return h.scan.leafSource; })
      .def_property_readonly("kappa", [](const ScanHandle& h) { return h.scan.kappa; })
      .def_property_readonly("start_point",
                             [](const ScanHandle& h) {
                               return std::vector<double>(h.scan.start.point.data(),
                                                          h.scan.start.point.data() + 3);
                             })
      .def_property_readonly("start_normal",
                             [](const ScanHandle& h) {
                               return std::vector<double>(h.scan.start.normal.data(),
                                                          h.scan.start.normal.data() + 3);
                             })
      .def_property_readonly("scan_seconds", [](const ScanHandle& h) { return h.scan.scanSeconds; })
      .def("__repr__", [](const ScanHandle& h) {
        return "<csfa.ScanResult " + std::to_string(h.scan.scan.points.size()) + " points, " +
               std::to_string(h.scan.scan.probeCount()) + " probes>";
      });
}

}  // namespace csfa::python

PYBIND11_MODULE(csfa, m) {
  using namespace csfa;
  using namespace csfa::python;
  m.doc() = "Complete-Surface-Finding Algorithm (Poole et al., Sensors 2021): simulated scans of meshes";
  bindErrors(m);
  bindMesh(m);
  bindScanResult(m);
  m.attr("SURFACE") = static_cast<int>(ProbeOutcome::Surface);
  m.attr("BOUNDARY") = static_cast<int>(ProbeOutcome::Boundary);
  // The toolkit's version and the libraries it was built with, as run.json's "versions".
  py::dict versions;
  for (const auto& [name, version] : libraryVersions()) versions[py::str(name)] = version;
  m.attr("__version__") = versions["csfa"];
  m.attr("versions") = versions;

  m.def(
      "pieces",
      [] {
        std::vector<std::string> names;
        for (const meshes::PieceInfo& p : meshes::pieces()) names.push_back(p.name);
        return names;
      },
      "Names of the built-in test pieces");
  m.def("piece_info", &pieceInfo, py::arg("name"), "name, description, kappa_max (1/mm), default_step (mm)");
  m.def("make_piece", &meshes::makePiece, py::arg("name"), "A built-in test piece as a Mesh");
  m.def(
      "load_mesh",
      [](const std::string& path, double scale) {
        LoadResult r = loadMesh(path, {scale});
        if (r.droppedDegenerateFaces > 0)
          PyErr_WarnEx(
              PyExc_UserWarning,
              (path + ": dropped " + std::to_string(r.droppedDegenerateFaces) + " degenerate faces").c_str(),
              1);
        return std::move(r.mesh);
      },
      py::arg("path"), py::arg("scale") = 1.0, "Loads STL/PLY/OBJ/...; scale converts file units to mm");
  m.def("scan", &csfa::python::scan, py::arg("mesh"), py::arg("step") = py::none(), py::kw_only(),
        py::arg("evaluate") = true, scanDoc().c_str());
  m.def("evaluate", &csfa::python::evaluate, py::arg("mesh"), py::arg("points"), py::arg("step") = 3.0,
        py::arg("rim_band") = 5.0, py::arg("samples") = 0, py::arg("gt_seed") = 1,
        "Coverage, largest gap and over-sampling of N x 3 points against a mesh, as `csfa eval` prints them");
  m.def("raster", &csfa::python::raster, py::arg("points"), py::arg("normals"), py::arg("spacing") = 3.0,
        py::kw_only(), py::arg("prefer") = py::none(), py::arg("mesh") = py::none(),
        "The raster path for the NDT pass through N x 3 points with N x 3 normals, as `csfa raster` makes "
        "it: a dict of points and normals (W x 3, the waypoints in driving order), segments (K x 3: "
        "first waypoint, count, row) and metrics (raster.json's figures; coverage needs mesh). spacing: "
        "the pitch d, mm; prefer: the row direction [dx, dy, dz] (default: the points' principal axis)");
}
