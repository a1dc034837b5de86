#pragma once
// One simulated scan end to end (DESIGN.md, "Data flow"): mesh -> Embree scene -> tri-laser -> the drive
// loop (scan/drive.h) with CSFA and, optionally, the UR10e, then the metrics against the mesh. What
// `csfa scan` runs, usable from experiments and tests.
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "csfa/metrics/accuracy.h"
#include "csfa/metrics/coverage.h"
#include "csfa/metrics/path_metrics.h"
#include "csfa/planner/csfa.h"
#include "csfa/robot/robot_setup.h"
#include "csfa/scan/planner_setup.h"
#include "csfa/scan/record_replay.h"
#include "csfa/sensor/sensor_model.h"

namespace csfa {

class ScanCheckpoint;  // scan/checkpoint.h

// The planner's options (PlannerSetup: step, kappa, leaf, auto-leaf, online, reach, ...) and the
// simulation's.
struct SimulatedScanOptions : PlannerSetup {
  std::optional<Eigen::Vector3d> start;             // operator's start point (nearest surface point is used);
                                                    // default: the vertex nearest the box centre that is at
                                                    // least 2 beam radii from any rim (when none is: the
                                                    // nearest such face centroid, then surface sample)
  std::optional<Eigen::Vector3d> startNormal;       // sensor side at the start; default the face normal
  SensorModelOptions sensor;                        // which sensor (default the tri-laser), aperture, range
                                                    // window, noise, seed, faults, robust measurement
  RobotSetup robot;                                 // default: no robot
  bool evaluate = true;                             // compute coverage against the mesh
  CoverageOptions coverage;                         // step and rimBand are taken from the scan
  bool record = false;                              // keep every sensor reading (SimulatedScan::readings)
  ProgressCallback progress;                        // called every 10^5 probes
  ScanObserver observe;                             // called every observeEvery probes with the result so far
  std::size_t observeEvery = std::size_t{1} << 16;  // >= 1; default 2^16
  const std::atomic<bool>* cancel = nullptr;        // stops the scan when set (SimulatedScan::cancelled)
  ScanCheckpoint* checkpoint = nullptr;             // when set, the scan reads through it: checkpoints every
                                                    // N probes, and replays a resumed checkpoint first
  ProbeStreamOptions stream;                        // where the probe records go (planner.h); default: all in
                                                    // memory. The CLI streams into its staged output folder
                                                    // (ScanFileOptions::streamAbove)
};

// Fields by key (as describeFields(PlannerSetup&)): the planner's, then the start, the sensor's and
// the ground truth's. The robot's are describeFields(o.robot, f).
template <class Fields>
void describeFields(SimulatedScanOptions& o, Fields&& f) {
  describeFields(static_cast<PlannerSetup&>(o), f);
  f("start", o.start, "X,Y,Z: where the operator puts the sensor (nearest surface point is used)");
  f("start_normal", o.startNormal, "NX,NY,NZ: sensor side at the start (default: face normal)");
  f("sensor", o.sensor.spec, "trilaser (default), array:N, line:N or point (see README, Sensor models)");
  f("beam_radius", o.sensor.beams.beamRadius,
    "Beam circle radius (trilaser, point) or half-width (array, line), mm; (0, 100]");
  f("noise", o.sensor.beams.noiseSigma, "Range noise sigma per beam, mm; [0, 2]");
  f("seed", o.sensor.beams.seed, "Sensor noise and fault seed");
  f("misalign", o.sensor.beams.faults.misalignDeg,
    "Every beam tilted by this angle in a fixed random direction, deg; [0, 90)");
  f("dropout", o.sensor.beams.faults.dropout, "Probability that a beam returns nothing; [0, 1]");
  f("outliers", o.sensor.beams.faults.outliers,
    "Probability that a beam returns a wrong range, uniform in the window; [0, 1]");
  f("max_incidence", o.sensor.beams.faults.maxIncidenceDeg,
    "A beam steeper than this to the surface returns nothing, deg; (0, 90]");
  f("robust", o.sensor.robust,
    "Robust measurement: re-read once, then discard, readings that disagree with the parent or whose beams "
    "are inconsistent");
  f("gt_seed", o.coverage.seed, "Ground-truth sampling seed");
  f("samples", o.coverage.samples, "Ground-truth samples (0: 4 per d^2)");
}

struct SimulatedScan {
  ScanResult scan;
  CoverageReport coverage;  // when evaluate
  PathMetrics path;
  double leafWidth = 0.0;                        // w used (the exclusion radius for the proximity memory), mm
  MemoryBackend memory = MemoryBackend::Octree;  // backend used
  std::string leafSource;       // "--leaf", "Eq. (3) with --kappa", "auto: ...", "online: ..."
  std::optional<double> kappa;  // curvature Eq. (3) was given (--kappa or --auto-leaf), 1/mm
  Hypothesis start;             // resolved start
  Aabb workspace;
  std::optional<RobotScanReport> robot;  // with a robot
  // The surface the robot's reach leaves uncovered: ground-truth samples (the coverage sampling) not
  // within d of a discovered point whose nearest probe target is an unreachable one. Zero when every
  // target was reachable; the whole part when the start is out of reach. Needs evaluate.
  std::size_t unreachableSamples = 0;
  double unreachableArea = 0.0;            // mm^2: their share of the ground truth x mesh area
  std::vector<ReadingRecord> readings;     // every sensor reading, when record
  std::optional<AccuracyReport> accuracy;  // point and normal error against the mesh (evaluateScan)
  std::size_t sensorMoves = 0;             // extra sensor positions beyond one per probe (the point sensor's)
  double sensorMovesLength = 0.0;          // the path those took (out from the probe's pose and back), mm
  std::size_t rejectedReadings = 0, remeasuredReadings = 0;  // robust measurement
  bool cancelled = false;                                    // stopped by options.cancel
  double scanSeconds = 0.0;                                  // planner + sensor wall time
  double evalSeconds = 0.0;                                  // metrics wall time
};

// The checks that need no mesh: the planner's set-up (validate(PlannerSetup)), the sensor's, the
// robot's, and the rules that need a robot. simulateScan() makes them first; `csfa scan` before it loads
// the mesh, `csfa sweep` for every case before it writes its folder. Throws ParameterError naming the
// option.
void validate(const SimulatedScanOptions& options);

// Throws ParameterError / InputError for bad options or a start point that sees no surface. A
// cancelled scan is not evaluated (its caller publishes nothing).
SimulatedScan simulateScan(const TriangleMesh& mesh, const SimulatedScanOptions& options);

// The part of simulateScan() after the sensor exists, shared with `csfa replay` (a ReplaySensor) and
// `csfa serve` (a remote sensor): CSFA with `planner`, the robot from options.robot (or `robot` when
// given, e.g. one that forwards moves to a controller), recording when options.record; no metrics
// against a mesh (evaluateScan). The mesh-free fields of options are used (start, sensor and mesh
// fields are ignored). `scene` is what the avoidance's range camera images (robot/range_camera.h; the
// simulation's mesh); without one (replay, serve) the camera takes no views.
SimulatedScan scanWith(Sensor& sensor, const Hypothesis& start, const SimulatedScanOptions& options,
                       const ResolvedPlanner& planner, Robot* robot = nullptr,
                       const RayCaster* scene = nullptr);

// Coverage (and the robot's unreachable area) of `scan` against the mesh; fills scan.coverage and
// scan.accuracy. `accuracy`, when given, is the accuracy report already computed beside the scan
// (scan/beside_scan.h); it is used instead of computing it again.
void evaluateScan(const TriangleMesh& mesh, const SimulatedScanOptions& options, SimulatedScan& scan,
                  std::optional<AccuracyReport> accuracy = std::nullopt);

// The start hypothesis for a mesh: the nearest surface point to options.start (or the default start)
// with the face normal or options.startNormal. Throws ParameterError("start", ...).
Hypothesis resolveStart(const TriangleMesh& mesh, const SimulatedScanOptions& options);

}  // namespace csfa
