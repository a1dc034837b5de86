#include "csfa/geometry/tangent_frame.h"

#include <Eigen/Geometry>

#include "csfa/geometry/unit_vector.h"

namespace csfa {

TangentFrame tangentFrame(const Eigen::Vector3d& normal) {
  const Eigen::Vector3d n = unitVector(normal);
  int i = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(n[k]) < std::abs(n[i])) i = k;
  Eigen::Vector3d e = Eigen::Vector3d::Unit(i);
  const Eigen::Vector3d x = (e - e.dot(n) * n).normalized();
  return {x, n.cross(x)};
}

}  // namespace csfa
