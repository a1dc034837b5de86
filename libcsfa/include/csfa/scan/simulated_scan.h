#pragma once
// One simulated scan end to end (DESIGN.md, "Data flow"): mesh -> Embree scene -> tri-laser -> CSFA,
// then the metrics against the mesh. What `csfa scan` runs, usable from experiments and tests.
#include <optional>
#include <string>

#include "csfa/metrics/coverage.h"
#include "csfa/metrics/path_metrics.h"
#include "csfa/planner/csfa.h"
#include "csfa/sensor/tri_laser.h"

namespace csfa {

struct SimulatedScanOptions {
  double step = 3.0;                           // d, mm; (0, 1000]
  std::optional<double> kappa;                 // max principal curvature for Eq. (3), 1/mm; >= 0
  std::optional<double> leafWidth;             // overrides Eq. (3), mm; > 0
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
};

struct SimulatedScan {
  ScanResult scan;
  CoverageReport coverage;          // when evaluate
  PathMetrics path;
  double leafWidth = 0.0;           // w used, mm
  std::string leafSource;           // "--leaf", "Eq. (3) with --kappa"
  Hypothesis start;                 // resolved start
  Aabb workspace;
  double scanSeconds = 0.0;         // planner + sensor wall time
  double evalSeconds = 0.0;         // metrics wall time
};

// Throws ParameterError / InputError for bad options or a start point that sees no surface.
SimulatedScan simulateScan(const TriangleMesh& mesh, const SimulatedScanOptions& options);

}  // namespace csfa
