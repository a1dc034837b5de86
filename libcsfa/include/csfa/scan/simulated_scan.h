#pragma once
// One simulated scan end to end (DESIGN.md, "Data flow"): mesh -> Embree scene -> tri-laser -> the drive
// loop (scan/drive.h) with CSFA and, optionally, the UR10e, then the metrics against the mesh. What
// `csfa scan` runs, usable from experiments and tests.
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "csfa/metrics/coverage.h"
#include "csfa/metrics/path_metrics.h"
#include "csfa/planner/csfa.h"
#include "csfa/robot/robot_setup.h"
#include "csfa/scan/planner_setup.h"
#include "csfa/scan/record_replay.h"
#include "csfa/sensor/tri_laser.h"

namespace csfa {

// The planner's options (PlannerSetup: step, kappa, leaf, auto-leaf, online, reach, ...) and the
// simulation's.
struct SimulatedScanOptions : PlannerSetup {
  std::optional<Eigen::Vector3d> start;        // operator's start point (nearest surface point is used);
                                               // default: the vertex nearest the box centre that is at
                                               // least 2 beam radii from any rim
  std::optional<Eigen::Vector3d> startNormal;  // sensor side at the start; default the face normal
  TriLaserOptions sensor;                      // beam radius, range window, noise, seed
  RobotSetup robot;                            // default: no robot
  bool evaluate = true;                        // compute coverage against the mesh
  CoverageOptions coverage;                    // step and rimBand are taken from the scan
  bool record = false;                         // keep every sensor reading (SimulatedScan::readings)
  ProgressCallback progress;                   // called every 10^5 probes
  const std::atomic<bool>* cancel = nullptr;   // stops the scan when set (SimulatedScan::cancelled)
};

// Fields by key (as describeFields(PlannerSetup&)): the planner's, then the start, the sensor's and
// the ground truth's. The robot's are describeFields(o.robot, f).
template <class Fields>
void describeFields(SimulatedScanOptions& o, Fields&& f) {
  describeFields(static_cast<PlannerSetup&>(o), f);
  f("start", o.start, "X,Y,Z: where the operator puts the sensor (nearest surface point is used)");
  f("start_normal", o.startNormal, "NX,NY,NZ: sensor side at the start (default: face normal)");
  f("beam_radius", o.sensor.beamRadius, "Tri-laser beam circle radius, mm; (0, 100]");
  f("noise", o.sensor.noiseSigma, "Range noise sigma, mm; [0, 1]");
  f("seed", o.sensor.seed, "Sensor noise seed");
  f("gt_seed", o.coverage.seed, "Ground-truth sampling seed");
  f("samples", o.coverage.samples, "Ground-truth samples (0: 4 per d^2)");
}

struct SimulatedScan {
  ScanResult scan;
  CoverageReport coverage;          // when evaluate
  PathMetrics path;
  double leafWidth = 0.0;           // w used (the exclusion radius for the proximity memory), mm
  MemoryBackend memory = MemoryBackend::Octree;  // backend used
  std::string leafSource;           // "--leaf", "Eq. (3) with --kappa", "auto: ...", "online: ..."
  std::optional<double> kappa;      // curvature Eq. (3) was given (--kappa or --auto-leaf), 1/mm
  Hypothesis start;                 // resolved start
  Aabb workspace;
  std::optional<RobotScanReport> robot;  // with a robot
  // The surface the robot's reach leaves uncovered: ground-truth samples (the coverage sampling) not
  // within d of a discovered point whose nearest probe target is an unreachable one. Zero when every
  // target was reachable; the whole part when the start is out of reach. Needs evaluate.
  std::size_t unreachableSamples = 0;
  double unreachableArea = 0.0;     // mm^2: their share of the ground truth x mesh area
  std::vector<ReadingRecord> readings;  // every sensor reading, when record
  bool cancelled = false;           // stopped by options.cancel
  double scanSeconds = 0.0;         // planner + sensor wall time
  double evalSeconds = 0.0;         // metrics wall time
};

// Throws ParameterError / InputError for bad options or a start point that sees no surface.
SimulatedScan simulateScan(const TriangleMesh& mesh, const SimulatedScanOptions& options);

// The part of simulateScan() after the sensor exists, shared with `csfa replay` (a ReplaySensor) and
// `csfa serve` (a remote sensor): CSFA with `planner`, the robot from options.robot (or `robot` when
// given, e.g. one that forwards moves to a controller), recording when options.record; no metrics
// against a mesh (evaluateScan). The mesh-free fields of options are used (start, sensor and mesh
// fields are ignored).
SimulatedScan scanWith(Sensor& sensor, const Hypothesis& start, const SimulatedScanOptions& options,
                       const ResolvedPlanner& planner, Robot* robot = nullptr);

// Coverage (and the robot's unreachable area) of `scan` against the mesh; fills scan.coverage.
void evaluateScan(const TriangleMesh& mesh, const SimulatedScanOptions& options, SimulatedScan& scan);

// The start hypothesis for a mesh: the nearest surface point to options.start (or the default start)
// with the face normal or options.startNormal. Throws ParameterError("start", ...).
Hypothesis resolveStart(const TriangleMesh& mesh, const SimulatedScanOptions& options);

}  // namespace csfa
