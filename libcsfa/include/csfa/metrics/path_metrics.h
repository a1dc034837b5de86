#pragma once
// Cost of the probe sequence as the sensor travels it.
#include <cstddef>

#include "csfa/planner/csfa.h"

namespace csfa {

struct PathMetrics {
  std::size_t probes = 0;
  std::size_t boundaryProbes = 0;
  double pathLength = 0.0;           // sum of sensor-origin moves between consecutive probes, mm
  std::size_t rearrangements = 0;    // moves longer than 2 d (backtracking across the part)
  double rearrangementLength = 0.0;  // mm travelled in those moves
};

PathMetrics pathMetrics(const ScanResult& scan, double step);

}  // namespace csfa
