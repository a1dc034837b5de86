#pragma once
// Cost of the probe sequence as the sensor travels it.
#include <cstddef>

#include "csfa/planner/csfa.h"

namespace csfa {

struct PathMetrics {
  std::size_t probes = 0;
  std::size_t boundaryProbes = 0;
  double pathLength = 0.0;           // sum of sensor-origin moves between consecutive probes, mm
  double targetPathLength = 0.0;     // sum of the moves between consecutive probes' targets (the path on
                                     // the part), mm. The sensor's path scales it by (R + s) / R over a
                                     // convex radius R at stand-off s (1.2 on the 150 mm sphere at 30 mm)
                                     // and by (R - s) / R inside a concave one, whatever the order
  std::size_t rearrangements = 0;    // moves longer than 2 d (backtracking across the part)
  double rearrangementLength = 0.0;  // mm travelled in those moves
};

PathMetrics pathMetrics(const ScanResult& scan, double step);

}  // namespace csfa
