#include "csfa/scan/simulated_scan.h"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "csfa/curvature/principal_curvatures.h"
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

  if (o.autoLeaf && o.kappa) throw ParameterError("--auto-leaf and --kappa exclude each other: give one");
  MemoryBackend memory = o.memory;
  if (o.online) {
    if (o.leafWidth || o.kappa || o.autoLeaf)
      throw ParameterError("--online needs neither --kappa, --auto-leaf nor --leaf: give none of them");
    out.leafWidth = kOnlineRadiusPerStep * o.step;
    out.leafSource = "online: proximity memory, exclusion radius d/sqrt(2)";
    memory = MemoryBackend::Proximity;
  } else if (o.leafWidth) {
    out.leafWidth = *o.leafWidth;
    out.leafSource = "--leaf";
  } else if (o.kappa) {
    out.leafWidth = leafWidthForCurvature(o.step, *o.kappa);
    out.leafSource = "Eq. (3) with --kappa";
    out.kappa = o.kappa;
  } else if (o.autoLeaf) {
    const CurvatureSummary c = summarizeCurvature(principalCurvatures(mesh));
    out.kappa = c.robustMax;
    out.leafWidth = leafWidthForCurvature(o.step, c.robustMax);
    char text[160];
    std::snprintf(text, sizeof text, "auto: Eq. (3) with the %.1f%% area quantile of max(|k1|,|k2|) = %.6g 1/mm",
                  100.0 * c.robustQuantile, c.robustMax);
    out.leafSource = text;
  } else {
    throw ParameterError("give --kappa (max principal curvature, 1/mm), --auto-leaf or --leaf (leaf width, mm)");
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
  out.memory = memory;
  planner.probeBudget = o.probeBudget;
  planner.recordDropped = o.recordDropped;
  validate(planner);

  // Size guard: the consuming rule takes at least one leaf (or ball) per probe, and the surface crosses
  // about area / w^2 of them; refuse runs that would need more than 5e7 probes before spending the
  // memory. --probe-budget lifts the guard.
  {
    const double area = surfaceArea(mesh);
    const double expected = area / (std::min(o.step, out.leafWidth) * std::min(o.step, out.leafWidth));
    if (o.probeBudget == 0 && expected > 5e7)
      throw ParameterError("--step " + std::to_string(o.step) + " mm / leaf " + std::to_string(out.leafWidth) +
                           " mm would need about " + std::to_string(static_cast<long long>(expected)) +
                           " probes on this " + std::to_string(static_cast<long long>(area)) +
                           " mm^2 part; use a larger step or give --probe-budget");
  }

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
