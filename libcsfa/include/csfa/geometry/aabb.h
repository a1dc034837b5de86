#pragma once
// Axis-aligned box in world coordinates (mm).
#include <Eigen/Core>
#include <limits>

namespace csfa {

struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());

  bool empty() const { return (max.array() < min.array()).any(); }
  void extend(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  // Box grown by `margin` mm on every side.
  Aabb grown(double margin) const { return {min.array() - margin, max.array() + margin}; }
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  Eigen::Vector3d extent() const { return max - min; }
};

}  // namespace csfa
