#include <Eigen/Geometry>
#include <cmath>

#include "csfa/raycast/ray_caster.h"

namespace csfa {

// Moller-Trumbore, double precision, both face sides hit.
std::optional<RayHit> BruteForceRayCaster::intersect(const Ray& ray) const {
  std::optional<RayHit> best;
  double bestT = ray.tMax;
  for (std::size_t f = 0; f < mesh_.faces.size(); ++f) {
    const auto& t = mesh_.faces[f];
    const Eigen::Vector3d& a = mesh_.vertices[t[0]];
    const Eigen::Vector3d e1 = mesh_.vertices[t[1]] - a, e2 = mesh_.vertices[t[2]] - a;
    const Eigen::Vector3d p = ray.direction.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-14) continue;
    const double inv = 1.0 / det;
    const Eigen::Vector3d s = ray.origin - a;
    const double u = s.dot(p) * inv;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = ray.direction.dot(q) * inv;
    if (v < 0.0 || u + v > 1.0) continue;
    const double dist = e2.dot(q) * inv;
    if (dist < 0.0 || dist > bestT) continue;
    bestT = dist;
    best = RayHit{dist, faceNormal(mesh_, f), f};
  }
  return best;
}

}  // namespace csfa
