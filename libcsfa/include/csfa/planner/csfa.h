#pragma once
// The Complete-Surface-Finding Algorithm (Algorithm 2 of Poole et al. 2021): a 3D flood fill over a
// memory of visited leaves, driven only by what the sensor measures.
//
// Deliberate deviation from the printed pseudo-code (AliasRule::Consuming, the default). As printed, the
// memory holds *measured* points but is tested with *hypothesised* ones, so a hypothesis whose leaf never
// receives a measured point can be hypothesised again and again and the scan has no termination bound
// (it over-samples a tube by two orders of magnitude and may not finish on a part with creases). Here:
//   * a probe occupies the leaf of its hypothesis as well as the leaf of the point it measured;
//   * a hypothesis popped from the open list whose leaf has meanwhile been taken is skipped (aliased);
//   * a probe with no data marks its hypothesis leaf as ambient space (a boundary) and hypothesises
//     nothing.
// Every probe therefore consumes a leaf that was free, so probes <= leaves in the workspace: termination
// by construction. AliasRule::Literal keeps the printed behaviour, bounded by a probe budget.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "csfa/geometry/aabb.h"
#include "csfa/memory/visited_memory.h"
#include "csfa/sensor/sensor.h"

namespace csfa {

enum class AliasRule {
  Consuming,  // every probe consumes a free leaf (default; terminates by construction)
  Literal,    // Algorithm 2 exactly as printed; needs a probe budget
};
AliasRule parseAliasRule(const std::string& name);  // "consuming" | "literal"; throws ParameterError
std::string toString(AliasRule rule);

struct CsfaOptions {
  double step = 3.0;               // step d between neighbouring hypotheses, mm; default 3; (0, 1000]
  double leafWidth = 0.0;          // memory leaf width w, mm; required, > 0 (see leaf_width.h)
  Aabb workspace;                  // reach Delta X: hypotheses outside are dropped; required, non-empty
  AliasRule rule = AliasRule::Consuming;
  MemoryBackend memory = MemoryBackend::Hash;  // visited-memory container; default hash (same answers as octree)
  std::size_t probeBudget = 0;     // stop after this many probes; 0 = none (Literal: 0 means 2e7)
  bool recordDropped = false;      // keep aliased hypotheses in ScanResult::dropped (diagnostics, tests)
};
void validate(const CsfaOptions& options);  // throws ParameterError naming the option

// A position to probe: the hypothesised surface point and the normal of the point it came from. The
// sensor is placed at stand-off along that normal and looks along its negative.
struct Hypothesis {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;
  std::int64_t parent = -1;  // index into ScanResult::points of the point it was hypothesised from
};

enum class ProbeOutcome { Surface, Boundary };

struct ProbeRecord {
  Eigen::Vector3d target;    // hypothesised surface point, mm
  SensorPose pose;           // where the sensor was
  ProbeOutcome outcome = ProbeOutcome::Boundary;
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();  // surface point measured (Surface only)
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
  std::size_t occupiedLeaves = 0;        // leaves taken at the end
  std::size_t memoryBytes = 0;           // memory backend footprint at the end
  bool budgetExhausted = false;          // stopped by probeBudget with the open list non-empty
  std::vector<Eigen::Vector3d> dropped;  // aliased hypotheses (only with recordDropped)
};

// The planner lives across a scan: open list, memory and result. runCsfa() drives it with a sensor; a
// robot-aware driver can reorder the open list between probes (Section 3's push-back).
class CsfaPlanner {
 public:
  CsfaPlanner(const CsfaOptions& options, const Hypothesis& start);
  ~CsfaPlanner();
  CsfaPlanner(CsfaPlanner&&) noexcept;
  CsfaPlanner& operator=(CsfaPlanner&&) noexcept;

  // Pops the next hypothesis worth probing (skipping aliased ones), or nothing when the scan is over.
  std::optional<Hypothesis> next();
  // Where the sensor goes for `h`: origin at `standoff` along h.normal, looking along -h.normal.
  static SensorPose poseFor(const Hypothesis& h, double standoff);
  // Feeds back the reading taken at `pose` for `h` (nothing = no data).
  void report(const Hypothesis& h, const SensorPose& pose, const std::optional<Measurement>& reading);
  // The open list, a stack whose back() is probed next; drivers may reorder it.
  std::vector<Hypothesis>& openList();
  const ScanResult& result() const;
  ScanResult takeResult();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

struct ScanProgress {
  std::size_t probes = 0, points = 0, open = 0;
};
using ProgressCallback = std::function<void(const ScanProgress&)>;

// Algorithm 2 end to end: the sensor is put at `start` (the operator's placement; lines 3-4), its
// reading (P1, N1) is the first hypothesis (line 5), then the flood fill runs until the open list is
// empty or the budget is spent. Throws InputError if the start placement sees no surface.
ScanResult runCsfa(Sensor& sensor, const Hypothesis& start, const CsfaOptions& options,
                   const ProgressCallback& progress = {}, std::size_t progressEvery = 100000);

}  // namespace csfa
