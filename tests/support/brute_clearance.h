#pragma once
// The oracle the avoidance tests check against: the arm's clearance to a point cloud by brute force.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "csfa/robot/collision_model.h"

namespace csfa::testing {

// Clearance of the body at q to every point grown by `margin` (the head a flat-ended cylinder), mm;
// 0 inside.
inline double bruteClearance(const Ur10e& arm, const JointVector& q, const ArmGeometry& g,
                             std::span<const Eigen::Vector3d> pts, double margin) {
  double best = std::numeric_limits<double>::infinity();
  for (const Capsule& c : armBodies(arm, q, g)) {
    for (const Eigen::Vector3d& p : pts) {
      double d = 0.0;
      if (!c.flat) {
        d = pointSegmentDistance(p, c.a, c.b) - c.radius;
      } else {
        const Eigen::Vector3d u = (c.b - c.a).normalized();
        const double t = (p - c.a).dot(u), len = (c.b - c.a).norm();
        const double radial = std::max(0.0, (p - c.a - t * u).norm() - c.radius);
        const double axial = t < 0 ? -t : std::max(0.0, t - len);
        d = std::hypot(radial, axial);
      }
      best = std::min(best, d - margin);
    }
  }
  return std::max(best, 0.0);
}

}  // namespace csfa::testing
