#include "csfa/planner/planner.h"

namespace csfa {

SensorPose poseFor(const Hypothesis& h, double standoff) {
  const Eigen::Vector3d n = h.normal.normalized();
  return {h.point + standoff * n, -n};
}

}  // namespace csfa
