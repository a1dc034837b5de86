#include "csfa/scan/simulated_scan.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "csfa/error.h"
#include "csfa/mesh/sample.h"
#include "csfa/raycast/embree_scene.h"
#include "csfa/scan/checkpoint.h"
#include "csfa/scan/drive.h"

namespace csfa {

namespace {

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// The candidate nearest `centre` whose distance to the mesh's rims is at least `clearance`, if any.
std::optional<Eigen::Vector3d> nearestClear(const TriangleMesh& mesh,
                                            const std::vector<Eigen::Vector3d>& candidates,
                                            const Eigen::Vector3d& centre, double clearance) {
  const std::vector<double> rim = distancesToBoundary(mesh, candidates, clearance);
  double best = std::numeric_limits<double>::infinity();
  std::optional<Eigen::Vector3d> pick;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const double d = (candidates[i] - centre).squaredNorm();
    if (rim[i] >= clearance && d < best) {
      best = d;
      pick = candidates[i];
    }
  }
  return pick;
}

// The vertex nearest the box centre that is `clearance` from every rim. When no vertex is (a coarse
// mesh, whose vertices all lie on its rims: a CAD export's flat face is its corners alone), the face
// centroid nearest the centre that is, then a seeded sample of the surface.
Eigen::Vector3d defaultStartPoint(const TriangleMesh& mesh, double clearance) {
  const Aabb box = boundingBox(mesh);
  const Eigen::Vector3d centre = 0.5 * (box.min + box.max);
  if (const auto v = nearestClear(mesh, mesh.vertices, centre, clearance)) return *v;
  std::vector<Eigen::Vector3d> centroids;
  centroids.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces)
    centroids.push_back((mesh.vertices[f[0]] + mesh.vertices[f[1]] + mesh.vertices[f[2]]) / 3.0);
  if (const auto c = nearestClear(mesh, centroids, centre, clearance)) return *c;
  const SurfaceSamples samples = sampleSurface(mesh, {.count = 4096, .seed = 1, .normals = false});
  if (const auto p = nearestClear(mesh, samples.points, centre, clearance)) return *p;
  throw ParameterError("start", "no point of the part lies " + formatNumber(clearance) +
                                    " mm (two beam radii) away from the mesh's rims: give a start point");
}

// Size guard: the consuming rule takes at least one leaf (or ball) per probe, and the surface crosses
// about area / w^2 of them; refuse runs that would need more than 5e7 probes before spending the
// memory. The probe budget lifts the guard.
void checkSize(const TriangleMesh& mesh, const SimulatedScanOptions& o, double cell) {
  const double area = surfaceArea(mesh);
  const double side = std::min(o.step, cell);
  const double expected = area / (side * side);
  if (o.probeBudget == 0 && expected > 5e7)
    throw ParameterError("step", "step " + formatNumber(o.step) + " mm with a memory cell of " +
                                     formatNumber(cell) + " mm would need about " + formatNumber(expected) +
                                     " probes on this " + formatNumber(area) +
                                     " mm^2 part; use a larger step or give a probe budget");
}

// Ground-truth samples lost to the robot's reach (SimulatedScan::unreachableSamples).
std::size_t unreachableSamples(const TriangleMesh& mesh, const SimulatedScanOptions& o,
                               const SimulatedScan& s) {
  const SurfaceSamples truth =
      sampleSurface(mesh, {.count = s.coverage.samples, .seed = o.coverage.seed, .normals = false});
  std::vector<Eigen::Vector3d> reached;
  for (const RobotMove& m : s.robot->moves)
    if (m.probe >= 0) reached.push_back(s.scan.probe(static_cast<std::size_t>(m.probe)).target);
  const std::vector<double> found = nearestDistances(s.scan.points, truth.points);
  const std::vector<double> toUnreachable = nearestDistances(s.robot->unreachable, truth.points);
  const std::vector<double> toReached = nearestDistances(reached, truth.points);
  std::size_t lost = 0;
  for (std::size_t i = 0; i < truth.points.size(); ++i)
    if (found[i] > o.step && toUnreachable[i] < toReached[i]) ++lost;
  return lost;
}

// Coverage by the points of the Surface probes not in `contactProbes` (ascending); `all` when none is.
double clearCoverage(const TriangleMesh& mesh, const CoverageOptions& c, const ScanResult& scan,
                     const std::vector<std::int64_t>& contactProbes, double all) {
  if (contactProbes.empty()) return all;
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(scan.points.size());
  auto contact = contactProbes.begin();
  std::size_t i = 0;
  for (const ProbeRecord& p : scan.probeRecords()) {
    const auto index = static_cast<std::int64_t>(i++);
    while (contact != contactProbes.end() && *contact < index) ++contact;
    if (p.outcome == ProbeOutcome::Surface && (contact == contactProbes.end() || *contact != index))
      kept.push_back(p.measured);
  }
  return evaluateCoverage(mesh, kept, c).coverage;
}

}  // namespace

void evaluateScan(const TriangleMesh& mesh, const SimulatedScanOptions& o, SimulatedScan& out,
                  std::optional<AccuracyReport> accuracy) {
  const auto t1 = std::chrono::steady_clock::now();
  CoverageOptions c = o.coverage;
  c.step = o.step;
  c.rimBand = o.sensor.beams.beamRadius;
  out.coverage = evaluateCoverage(mesh, out.scan.points, c);
  out.accuracy = accuracy ? *accuracy : evaluateAccuracy(mesh, out.scan.points, out.scan.normals);
  if (out.robot && !out.robot->unreachable.empty()) {
    out.unreachableSamples = unreachableSamples(mesh, o, out);
    out.unreachableArea = out.coverage.area * static_cast<double>(out.unreachableSamples) /
                          static_cast<double>(out.coverage.samples);
  }
  // The arm's true collisions: the simulated robot sees the mesh, the planner never does.
  if (out.robot && o.robot.checkCollisions) {
    out.robot->truth = checkMoves(ArmObstacle::fromMesh(mesh), Ur10e(ur10eOptions(o.robot)), out.robot->moves,
                                  o.robot.geometry);
    out.robot->truth->clearCoverage =
        clearCoverage(mesh, c, out.scan, out.robot->truth->contactProbes, out.coverage.coverage);
  }
  out.evalSeconds = seconds(t1);
}

Hypothesis resolveStart(const TriangleMesh& mesh, const SimulatedScanOptions& o) {
  const Eigen::Vector3d query = o.start ? *o.start : defaultStartPoint(mesh, 2.0 * o.sensor.beams.beamRadius);
  const ClosestPoint cp = closestPoint(mesh, query);
  // The operator puts the sensor on the part or holds it within the sensor's range of it.
  const double within = std::max(10.0, o.sensor.beams.maxRange);
  if (o.start && cp.distance > within)
    throw ParameterError("start", formatNumber(cp.distance) +
                                      " mm from the surface: put it on the part, or within " +
                                      formatNumber(within) + " mm of it (the sensor's range)");
  Eigen::Vector3d n = cp.normal;
  if (o.startNormal) {
    if (!(o.startNormal->norm() > 0.0)) throw ParameterError("start_normal", "must be a non-zero vector");
    n = o.startNormal->normalized();
  }
  return {cp.point, n, -1};
}

namespace {
// Arm rows compare the arm's motion times: without a robot there are none.
void requireRobotForArmRows(bool armRows, const RobotSetup& robot) {
  if (armRows && !robot.enabled())
    throw ParameterError("arm_rows", "needs --robot: the rule compares the arm's motion times");
}

// The shortest order's rows across the robot's reach (CsfaOptions::rowsAcross): the horizontal direction
// (normal to the base's z axis) from the base to the start, so the base joint sweeps the rows, which costs
// the arm the least motion per step. Not with --prefer, which sets the rows itself.
ResolvedPlanner withRobotRows(const ResolvedPlanner& resolved, const RobotSetup& robot,
                              const Hypothesis& start) {
  ResolvedPlanner r = resolved;
  requireRobotForArmRows(r.options.armRows, robot);
  if (!robot.enabled() || r.options.order != ProbeOrder::Shortest || r.options.prefer || r.options.rowsAcross)
    return r;
  const Eigen::Isometry3d base = ur10eOptions(robot).base;
  const Eigen::Vector3d up = base.linear().col(2);
  Eigen::Vector3d radial = start.point - base.translation();
  radial -= radial.dot(up) * up;
  if (radial.norm() > 1e-9 * (1.0 + start.point.norm())) r.options.rowsAcross = radial.normalized();
  return r;
}
}  // namespace

SimulatedScan scanWith(Sensor& sensor, const Hypothesis& start, const SimulatedScanOptions& o,
                       const ResolvedPlanner& resolved, Robot* robot, const RayCaster* scene) {
  SimulatedScan out;
  out.leafWidth = resolved.cell;
  out.leafSource = resolved.cellSource;
  out.kappa = resolved.kappa;
  out.memory = resolved.options.memory;
  out.workspace = resolved.options.workspace;
  out.start = start;
  Sensor& source = o.checkpoint ? o.checkpoint->attach(sensor) : sensor;
  RecordingSensor recorder(source);
  Sensor& probe = o.record ? static_cast<Sensor&>(recorder) : source;
  std::unique_ptr<SimulatedUr10e> arm;
  std::optional<RobotInLoop> loop;
  if (o.robot.enabled()) {
    validate(o.robot);
    if (!robot) {
      arm = std::make_unique<SimulatedUr10e>(ur10eOptions(o.robot), o.robot.motion.home);
      robot = arm.get();
    }
    loop.emplace(RobotInLoop{*robot,
                             motionOptions(o.robot, resolved.options.step, resolved.kappa, sensor.standoff()),
                             out.workspace, std::nullopt});
    if (o.robot.avoidCollisions) loop->avoid = AvoidanceSetup{o.robot.geometry, o.robot.avoidance, scene};
    loop->step = resolved.options.step;
  }
  const std::unique_ptr<Planner> planner = makePlanner(withRobotRows(resolved, o.robot, start));
  planner->streamProbes(o.stream);
  const auto t0 = std::chrono::steady_clock::now();
  DriveResult r = drive(*planner, probe, start, {o.progress, 100000, o.cancel, o.observe, o.observeEvery},
                        loop ? &*loop : nullptr);
  out.scanSeconds = seconds(t0);
  out.scan = std::move(r.scan);
  out.robot = std::move(r.robot);
  out.cancelled = r.cancelled;
  if (o.checkpoint) {
    if (out.cancelled) o.checkpoint->write();  // a stopped scan keeps every probe it took
    o.checkpoint->detach();                    // `sensor` may not outlive this call
  }
  if (o.record) out.readings = recorder.log();
  out.path = pathMetrics(out.scan, resolved.options.step);
  out.sensorMoves = r.sensorMoves;
  out.sensorMovesLength = r.sensorMovesLength;
  out.path.probes += r.sensorMoves;
  out.path.pathLength += r.sensorMovesLength;
  out.rejectedReadings = sensor.rejectedReadings();
  out.remeasuredReadings = sensor.remeasuredReadings();
  return out;
}

void validate(const SimulatedScanOptions& o) {
  validate(static_cast<const PlannerSetup&>(o));
  validate(o.sensor);
  validate(o.robot);
  requireRobotForArmRows(o.armRows, o.robot);
}

SimulatedScan simulateScan(const TriangleMesh& mesh, const SimulatedScanOptions& o) {
  if (mesh.faces.empty()) throw InputError("the mesh has no faces");
  validate(o);
  const ResolvedPlanner resolved = resolvePlanner(o, &mesh);
  const Hypothesis start = resolveStart(mesh, o);
  checkSize(mesh, o, resolved.cell);
  const EmbreeScene scene(mesh);
  const std::unique_ptr<Sensor> sensor = makeSensor(scene, o.sensor);
  SimulatedScan out = scanWith(*sensor, start, o, resolved, nullptr, &scene);
  if (o.evaluate && !out.cancelled) evaluateScan(mesh, o, out);
  return out;
}

}  // namespace csfa
