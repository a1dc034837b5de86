#pragma once
// Exact surfaces behind the RayCaster seam, for the sensor tests: rays meet the true plane, sphere or
// cylinder (no facets), and the hit carries the true normal on the sensor side.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "csfa/raycast/ray_caster.h"

namespace csfa::testing {

class AnalyticPlane final : public RayCaster {
 public:
  AnalyticPlane(Eigen::Vector3d point, Eigen::Vector3d normal) : p_(point), n_(normal.normalized()) {}
  std::optional<RayHit> intersect(const Ray& ray) const override {
    const double denom = n_.dot(ray.direction);
    if (std::abs(denom) < 1e-15) return std::nullopt;
    const double t = n_.dot(p_ - ray.origin) / denom;
    if (!(t >= 0.0 && t <= ray.tMax)) return std::nullopt;
    return RayHit{t, n_, 0};
  }

 private:
  Eigen::Vector3d p_, n_;
};

// |x - c| = R seen from outside (`inside` false: normals outwards) or from inside (a bowl: normals
// towards the centre, the ray meets the far wall).
class AnalyticSphere final : public RayCaster {
 public:
  AnalyticSphere(Eigen::Vector3d centre, double radius, bool inside = false)
      : c_(centre), r_(radius), inside_(inside) {}
  std::optional<RayHit> intersect(const Ray& ray) const override {
    const Eigen::Vector3d oc = ray.origin - c_;
    const double b = oc.dot(ray.direction), q = oc.squaredNorm() - r_ * r_;
    const double disc = b * b - q;
    if (disc < 0.0) return std::nullopt;
    const double t = inside_ ? -b + std::sqrt(disc) : -b - std::sqrt(disc);
    if (!(t >= 0.0 && t <= ray.tMax)) return std::nullopt;
    const Eigen::Vector3d out = (ray.origin + t * ray.direction - c_).normalized();
    return RayHit{t, inside_ ? Eigen::Vector3d(-out) : out, 0};
  }
  // True normal (sensor side) at the surface point nearest `p`, and the distance of `p` from the surface.
  Eigen::Vector3d normalNear(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d out = (p - c_).normalized();
    return inside_ ? Eigen::Vector3d(-out) : out;
  }
  double distance(const Eigen::Vector3d& p) const { return std::abs((p - c_).norm() - r_); }

 private:
  Eigen::Vector3d c_;
  double r_;
  bool inside_;
};

// y^2 + z^2 = R^2 in a local frame (axis along local x) placed in the world by the rotation `toWorld`,
// seen from outside: normals point away from the axis.
class AnalyticCylinder final : public RayCaster {
 public:
  explicit AnalyticCylinder(double radius, Eigen::Matrix3d toWorld = Eigen::Matrix3d::Identity())
      : r_(radius), rot_(toWorld) {}
  std::optional<RayHit> intersect(const Ray& ray) const override {
    const Eigen::Vector3d lo = rot_.transpose() * ray.origin, ld = rot_.transpose() * ray.direction;
    const Eigen::Vector2d o(lo.y(), lo.z()), d(ld.y(), ld.z());
    const double a = d.squaredNorm();
    if (a < 1e-15) return std::nullopt;
    const double b = o.dot(d) / a, q = (o.squaredNorm() - r_ * r_) / a;
    const double disc = b * b - q;
    if (disc < 0.0) return std::nullopt;
    const double t = -b - std::sqrt(disc);
    if (!(t >= 0.0 && t <= ray.tMax)) return std::nullopt;
    return RayHit{t, normalNear(ray.origin + t * ray.direction), 0};
  }
  Eigen::Vector3d normalNear(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d l = rot_.transpose() * p;
    return rot_ * Eigen::Vector3d(0, l.y(), l.z()).normalized();
  }
  double distance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d l = rot_.transpose() * p;
    return std::abs(std::hypot(l.y(), l.z()) - r_);
  }

 private:
  double r_;
  Eigen::Matrix3d rot_;
};

inline double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / 3.14159265358979323846;
}

}  // namespace csfa::testing
