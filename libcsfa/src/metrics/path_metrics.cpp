#include "csfa/metrics/path_metrics.h"

namespace csfa {

PathMetrics pathMetrics(const ScanResult& scan, double step) {
  PathMetrics m;
  m.probes = scan.probeCount();
  m.boundaryProbes = scan.boundaryProbes;
  for (std::size_t i = 1; i < scan.probeCount(); ++i) {
    const double move = (scan.probe(i).pose.origin - scan.probe(i - 1).pose.origin).norm();
    m.pathLength += move;
    if (move > 2.0 * step) {
      ++m.rearrangements;
      m.rearrangementLength += move;
    }
  }
  return m;
}

}  // namespace csfa
