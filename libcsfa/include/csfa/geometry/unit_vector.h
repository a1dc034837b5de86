#pragma once
// v.normalized(), bit for bit, without its square root and division when they would give v back: the
// scan normalises the same unit normals again and again (the reading's, the pose's axis, the beams'
// axis, the tangent frame's), and about two thirds of them already have a squared norm of exactly 1 or
// 1 + 2^-52, the only doubles whose correctly rounded square root is 1.
#include <Eigen/Core>
#include <cmath>

namespace csfa {

inline Eigen::Vector3d unitVector(const Eigen::Vector3d& v) {
  const double s = v.squaredNorm();
  if (s == 1.0 || s == 1.0 + 0x1p-52) return v;
  if (!(s > 0.0)) return v;  // as Eigen's normalized(): zero (and NaN) come back unchanged
  return v / std::sqrt(s);
}

}  // namespace csfa
