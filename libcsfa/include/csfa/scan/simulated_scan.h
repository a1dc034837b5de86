#pragma once
// One simulated scan end to end (DESIGN.md, "Data flow"): mesh -> Embree scene -> tri-laser -> CSFA,
// then the metrics against the mesh. What `csfa scan` runs, usable from experiments and tests.
#include <functional>
#include <optional>
#include <string>

#include "csfa/metrics/coverage.h"
#include "csfa/metrics/path_metrics.h"
#include "csfa/planner/csfa.h"
#include "csfa/sensor/tri_laser.h"

namespace csfa {

// Runs the planner against the sensor (runCsfa's signature); a robot-aware driver replaces it
// (csfa/robot/robot_scan.h).
using ScanDriver = std::function<ScanResult(Sensor&, const Hypothesis&, const CsfaOptions&, const ProgressCallback&)>;

struct SimulatedScanOptions {
  double step = 3.0;                           // d, mm; (0, 1000]
  std::optional<double> kappa;                 // max principal curvature for Eq. (3), 1/mm; >= 0
  std::optional<double> leafWidth;             // overrides Eq. (3), mm; > 0
  bool autoLeaf = false;                       // Eq. (3) with the mesh's robust curvature maximum
                                               // (csfa/curvature: area-weighted 99.5% quantile of
                                               // max |k|) instead of kappa; default off; excludes kappa
  bool online = false;                         // no curvature input at all: proximity memory with
                                               // exclusion radius d / sqrt(2) (see below); the leaf
                                               // options must then be unset
  std::optional<Eigen::Vector3d> start;        // operator's start point (nearest surface point is used);
                                               // default: the vertex nearest the box centre that is at
                                               // least 2 beam radii from any rim
  std::optional<Eigen::Vector3d> startNormal;  // sensor side at the start; default the face normal
  std::optional<Aabb> reach;                   // workspace; default the mesh box grown by reachMargin
  double reachMargin = 50.0;                   // mm; >= 0
  AliasRule rule = AliasRule::Consuming;
  MemoryBackend memory = MemoryBackend::Hash;  // visited-memory container; default hash (same answers as octree)
  std::size_t probeBudget = 0;                 // 0 = none (Literal: 2e7)
  bool recordDropped = false;
  TriLaserOptions sensor;                      // beam radius, range window, noise, seed
  bool evaluate = true;                        // compute coverage against the mesh
  CoverageOptions coverage;                    // step and rimBand are taken from the scan
  ProgressCallback progress;                   // called every 10^5 probes
  ScanDriver driver;                           // default (empty): runCsfa
};

// The online mode. A hypothesis is dropped when a point already taken lies within r = d / sqrt(2) of
// it: the radius within which an ideal square raster of pitch d covers every surface point, so a
// hypothesis that close adds nothing such a raster would add. A ball, unlike a leaf, does not depend on
// the surface's orientation against the world axes, and a step of length d leaves the ball of its
// start whatever the curvature (the measured chord is ~d(1 + (kappa d)^2 / 8) >= d > r), so no
// curvature bound is needed. The curvature the sensor measures between neighbouring readings is
// reported (planner/online_curvature.h) so the operator can see whether the step suits the part.
constexpr double kOnlineRadiusPerStep = 0.70710678118654752;  // 1 / sqrt(2)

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
  double scanSeconds = 0.0;         // planner + sensor wall time
  double evalSeconds = 0.0;         // metrics wall time
};

// Throws ParameterError / InputError for bad options or a start point that sees no surface.
SimulatedScan simulateScan(const TriangleMesh& mesh, const SimulatedScanOptions& options);

}  // namespace csfa
