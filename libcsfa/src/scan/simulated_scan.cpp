#include "csfa/scan/simulated_scan.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "csfa/error.h"
#include "csfa/planner/leaf_width.h"
#include "csfa/raycast/embree_scene.h"

namespace csfa {

namespace {

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

Eigen::Vector3d defaultStartPoint(const TriangleMesh& mesh, double clearance) {
  const Aabb box = boundingBox(mesh);
  const Eigen::Vector3d centre = 0.5 * (box.min + box.max);
  const std::vector<double> rim = distancesToBoundary(mesh, mesh.vertices, clearance);
  double best = std::numeric_limits<double>::infinity();
  std::size_t pick = mesh.vertices.size();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const double d = (mesh.vertices[i] - centre).squaredNorm();
    if (rim[i] >= clearance && d < best) {
      best = d;
      pick = i;
    }
  }
  if (pick == mesh.vertices.size())
    throw InputError("no vertex lies " + std::to_string(clearance) + " mm away from the mesh's rims: give --start");
  return mesh.vertices[pick];
}

}  // namespace

SimulatedScan simulateScan(const TriangleMesh& mesh, const SimulatedScanOptions& o) {
  if (mesh.faces.empty()) throw InputError("the mesh has no faces");
  if (!(o.reachMargin >= 0.0) || !std::isfinite(o.reachMargin))
    throw ParameterError("--reach-margin must be >= 0 mm");
  validate(o.sensor);
  SimulatedScan out;

  MemoryBackend memory = o.memory;
  if (o.online) {
    if (o.leafWidth || o.kappa) throw ParameterError("--online needs neither --kappa nor --leaf: give none of them");
    out.leafWidth = kOnlineRadiusPerStep * o.step;
    out.leafSource = "online: proximity memory, exclusion radius d/sqrt(2)";
    memory = MemoryBackend::Proximity;
  } else if (o.leafWidth) {
    out.leafWidth = *o.leafWidth;
    out.leafSource = "--leaf";
  } else if (o.kappa) {
    out.leafWidth = leafWidthForCurvature(o.step, *o.kappa);
    out.leafSource = "Eq. (3) with --kappa";
  } else {
    throw ParameterError("give --kappa (max principal curvature, 1/mm) or --leaf (leaf width, mm)");
  }
  out.workspace = o.reach ? *o.reach : boundingBox(mesh).grown(o.reachMargin);

  const Eigen::Vector3d query = o.start ? *o.start : defaultStartPoint(mesh, 2.0 * o.sensor.beamRadius);
  const ClosestPoint cp = closestPoint(mesh, query);
  if (o.start && cp.distance > 10.0)
    throw ParameterError("--start " + std::to_string(cp.distance) + " mm from the surface: put it on the part");
  Eigen::Vector3d n = cp.normal;
  if (o.startNormal) {
    if (!(o.startNormal->norm() > 0.0)) throw ParameterError("--start-normal must be a non-zero vector");
    n = o.startNormal->normalized();
  }
  out.start = {cp.point, n, -1};

  CsfaOptions planner;
  planner.step = o.step;
  planner.leafWidth = out.leafWidth;
  planner.workspace = out.workspace;
  planner.rule = o.rule;
  planner.memory = memory;
  planner.probeBudget = o.probeBudget;
  planner.recordDropped = o.recordDropped;
  validate(planner);

  const EmbreeScene scene(mesh);
  TriLaser sensor(scene, o.sensor);
  const auto t0 = std::chrono::steady_clock::now();
  out.scan = o.driver ? o.driver(sensor, out.start, planner, o.progress) : runCsfa(sensor, out.start, planner, o.progress);
  out.scanSeconds = seconds(t0);
  out.path = pathMetrics(out.scan, o.step);

  if (o.evaluate) {
    const auto t1 = std::chrono::steady_clock::now();
    CoverageOptions c = o.coverage;
    c.step = o.step;
    c.rimBand = o.sensor.beamRadius;
    out.coverage = evaluateCoverage(mesh, out.scan.points, c);
    out.evalSeconds = seconds(t1);
  }
  return out;
}

}  // namespace csfa
