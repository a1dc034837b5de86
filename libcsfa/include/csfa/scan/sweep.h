#pragma once
// Parameter sweeps: many simulated scans (meshes x steps x leaf widths ...) run on all cores. Each run
// builds its own ray scene, sensor and planner from its options alone, so a run's result does not
// depend on which thread ran it or on what ran beside it: parallel and serial sweeps are identical.
#include <vector>

#include "csfa/scan/simulated_scan.h"

namespace csfa {

struct SweepCase {
  const TriangleMesh* mesh = nullptr;  // must outlive the sweep; required
  SimulatedScanOptions options;        // its progress callback, if any, must be thread-safe
};

struct SweepOptions {
  bool parallel = true;  // run cases concurrently on TBB's threads; default true
};

// Results in case order. Throws what simulateScan throws (ParameterError for a case without a mesh).
std::vector<SimulatedScan> sweep(const std::vector<SweepCase>& cases, const SweepOptions& options = {});

}  // namespace csfa
