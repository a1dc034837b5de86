#include "csfa/metrics/path_metrics.h"

#include <optional>

namespace csfa {

PathMetrics pathMetrics(const ScanResult& scan, double step) {
  PathMetrics m;
  m.probes = scan.probeCount();
  m.boundaryProbes = scan.boundaryProbes;
  std::optional<Eigen::Vector3d> last;
  for (const ProbeRecord& p : scan.probeRecords()) {  // in order and in blocks, streamed records too
    if (last) {
      const double move = (p.pose.origin - *last).norm();
      m.pathLength += move;
      if (move > 2.0 * step) {
        ++m.rearrangements;
        m.rearrangementLength += move;
      }
    }
    last = p.pose.origin;
  }
  return m;
}

}  // namespace csfa
