#include "csfa/metrics/path_metrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <optional>
#include <vector>

namespace csfa {

PathMetrics pathMetrics(const ScanResult& scan, double step) {
  PathMetrics m;
  m.probes = scan.probeCount();
  m.boundaryProbes = scan.boundaryProbes;
  // In blocks of probes (streamed records too): the poses rebuilt in parallel, the moves summed in
  // probe order, so the sums are those of one pass in order.
  constexpr std::size_t kBlock = std::size_t{1} << 16;
  std::vector<Eigen::Vector3d> origins(std::min(kBlock, m.probes));
  std::optional<Eigen::Vector3d> last, lastTarget;
  scan.probeList.forEachBlock(kBlock, [&](std::size_t, std::span<const CompactProbe> records) {
    const std::size_t n = records.size();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i)
                          origins[i] = scan.expand(records[i]).pose.origin;
                      });
    for (std::size_t i = 0; i < n; ++i) {
      if (last) {
        const double move = (origins[i] - *last).norm();
        m.pathLength += move;
        if (move > 2.0 * step) {
          ++m.rearrangements;
          m.rearrangementLength += move;
        }
      }
      last = origins[i];
      const Eigen::Vector3d target(records[i].target[0], records[i].target[1], records[i].target[2]);
      if (lastTarget) m.targetPathLength += (target - *lastTarget).norm();
      lastTarget = target;
    }
  });
  return m;
}

}  // namespace csfa
