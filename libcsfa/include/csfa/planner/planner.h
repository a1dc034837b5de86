#pragma once
// The planner seam (DESIGN.md, "Data flow"): a planner is asked for the next target and told what the
// sensor read there. It never knows whether the sensor is simulated, a replayed log or real hardware,
// nor whether a robot carries it. CSFA (planner/csfa.h) is one implementation; the drive loop
// (scan/drive.h) runs any of them.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "csfa/sensor/sensor.h"

namespace csfa {

// A position to probe: the hypothesised surface point and the normal of the point it came from. The
// sensor is placed at stand-off along that normal and looks along its negative.
struct Hypothesis {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;
  std::int64_t parent = -1;  // index into ScanResult::points of the point it was hypothesised from
};

// Where the sensor goes for `h`: origin at `standoff` along h.normal, looking along -h.normal.
SensorPose poseFor(const Hypothesis& h, double standoff);

enum class ProbeOutcome { Surface, Boundary };

struct ProbeRecord {
  Eigen::Vector3d target;  // hypothesised surface point, mm
  SensorPose pose;         // where the sensor was
  ProbeOutcome outcome = ProbeOutcome::Boundary;
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();  // surface point measured (Surface only)
};

// A probe the crease retries (planner/csfa.h, CreaseRetryOptions) added after a step that failed.
enum class RetryKind : std::uint8_t {
  Shorter,  // the same direction at a shorter step, d/2, d/4, ...
  Tilted,   // the sensor tilted about the crease axis towards the probable second face
};
struct RetryRecord {
  std::size_t probe = 0;  // index into ScanResult::probes (its target and pose say where)
  RetryKind kind = RetryKind::Shorter;
  int rung = 1;  // position on the failed step's ladder, 1 = first retry
};

struct ScanResult {
  std::vector<Eigen::Vector3d> points;   // discovered surface points, in discovery order, mm
  std::vector<Eigen::Vector3d> normals;  // their measured unit normals (sensor side)
  std::vector<double> stepCurvature;     // per point: normal curvature along the step from its parent
                                         // (planner/online_curvature.h), 1/mm; NaN for the start
  std::vector<ProbeRecord> probes;       // every probe in order
  std::size_t hypotheses = 0;            // hypotheses put on the open list
  std::size_t aliased = 0;               // hypotheses dropped because their leaf was already taken
  std::size_t outsideWorkspace = 0;      // hypotheses dropped outside the workspace box
  std::size_t boundaryProbes = 0;        // probes that returned no data
  std::size_t occupiedLeaves = 0;        // leaves taken at the end, with the crease retries' pose
                                         // balls (planner/csfa.h): every probe consumed one
  std::size_t memoryBytes = 0;           // memory backend footprint at the end
  bool budgetExhausted = false;          // stopped by the probe budget with targets left
  std::vector<Eigen::Vector3d> dropped;  // aliased hypotheses (only when the planner records them)
  std::vector<RetryRecord> retries;      // crease retries, in probe order (empty when they are off)
  std::size_t primaryProbes = 0;         // probes of neighbours at the full step (not retries)
  std::size_t sharpTurns = 0;            // readings whose normal turned more than the sharp angle from
                                         // the parent's (CreaseRetryOptions::sharpDeg)
};

// Ask/tell. The drive loop calls begin() once with the start reading (P1, N1), then alternates
// next() and report() until next() returns nothing; a robot's motion policy may take several targets
// with next() and hand back the ones it does not probe with putBack() before the next report().
class Planner {
 public:
  virtual ~Planner() = default;
  // The first target: the reading at the operator's placement (Algorithm 2, lines 3-5).
  virtual void begin(const Hypothesis& first) = 0;
  // The next target worth probing, or nothing when the scan is over.
  virtual std::optional<Hypothesis> next() = 0;
  // Returns targets taken with next() but not probed; aside[0] is offered again first.
  virtual void putBack(const std::vector<Hypothesis>& aside) = 0;
  // The reading taken at `pose` for target `h` (nothing = no data: ambient space or out of reach).
  virtual void report(const Hypothesis& h, const SensorPose& pose,
                      const std::optional<Measurement>& reading) = 0;
  virtual std::size_t openTargets() const = 0;  // targets still waiting (for progress reports)
  // The targets the last report() put on the open list, in push order (a hint for Sensor::prefetch;
  // default: none). Valid until the next call of any other method.
  virtual std::span<const Hypothesis> lastPushed() const { return {}; }
  virtual const ScanResult& result() const = 0;
  virtual ScanResult takeResult() = 0;  // ends the scan: the planner is spent afterwards
};

struct ScanProgress {
  std::size_t probes = 0, points = 0, open = 0;
};
using ProgressCallback = std::function<void(const ScanProgress&)>;

}  // namespace csfa
