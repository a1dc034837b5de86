// Uses only public headers: Eq. (3) and the paper's tangent frame.
#include <cstdio>

#include "csfa/geometry/tangent_frame.h"
#include "csfa/planner/leaf_width.h"

int main() {
  const double w = csfa::leafWidthForCurvature(1.0, 1.0 / 150.0);
  const csfa::TangentFrame f = csfa::tangentFrame(Eigen::Vector3d::UnitZ());
  std::printf("%.6f %.1f\n", w, f.x.x());
  return (w > 0.57 && w < 0.58 && f.x.x() == 1.0) ? 0 : 1;
}
