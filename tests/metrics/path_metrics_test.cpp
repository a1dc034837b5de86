#include "csfa/metrics/path_metrics.h"

#include <gtest/gtest.h>

#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"

namespace csfa {
namespace {

PathMetrics scanPath(const TriangleMesh& mesh, ProbeOrder order) {
  SimulatedScanOptions o;
  o.step = 3.0;
  o.online = true;
  o.order = order;
  return simulateScan(mesh, o).path;
}

// The sensor stands 30 mm off the surface along the normal, so over a sphere of radius 150 its origin
// moves (150 + 30) / 150 = 1.2 times as far as the target it aims at, inside a bowl of the same radius
// (150 - 30) / 150 = 0.8 times, and on a plate as far: the targets' path is the path on the part.
// Each pose's normal is its parent's, not its target's, so a step's origin is off the radial line by
// the normal's turn over one step; and the bowl's rim probes aim past its edge, where the sensor's path
// does not scale. So 1 % on the sphere and the plate, 4 % in the bowl.
TEST(PathMetrics, TheTargetsPathIsTheSensorsOverTheStandOffsScale) {
  struct Case {
    TriangleMesh mesh;
    double scale, tolerance;
  };
  const Case cases[] = {
      {meshes::sphere(150), 1.2, 0.01}, {meshes::bowl(150), 0.8, 0.04}, {meshes::flatPlate(), 1.0, 0.01}};
  for (const Case& c : cases)
    for (const ProbeOrder order : {ProbeOrder::Lifo, ProbeOrder::Shortest}) {
      const PathMetrics m = scanPath(c.mesh, order);
      ASSERT_GT(m.targetPathLength, 100.0 * 3.0);
      EXPECT_NEAR(m.pathLength / m.targetPathLength, c.scale, c.tolerance * c.scale) << toString(order);
    }
}

}  // namespace
}  // namespace csfa
