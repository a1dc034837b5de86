#pragma once
// The seam between the simulated sensor and the geometry: anything that can shoot a ray at a surface.
// EmbreeScene is the fast implementation; BruteForceRayCaster is the test oracle.
#include <Eigen/Core>
#include <memory>
#include <optional>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa {

struct Ray {
  Eigen::Vector3d origin;     // mm
  Eigen::Vector3d direction;  // unit
  double tMax = 1e30;         // mm, farthest accepted hit
};

struct RayHit {
  double distance = 0.0;   // mm along the ray
  Eigen::Vector3d normal;  // unit geometric normal of the face hit, as the face is oriented
  std::size_t face = 0;
};

class RayCaster {
 public:
  virtual ~RayCaster() = default;
  // First hit along the ray within [0, tMax], or nothing.
  virtual std::optional<RayHit> intersect(const Ray& ray) const = 0;
  // Three rays at once (the tri-laser); the default loops over intersect().
  virtual void intersect3(const Ray (&rays)[3], std::optional<RayHit> (&hits)[3]) const {
    for (int i = 0; i < 3; ++i) hits[i] = intersect(rays[i]);
  }
};

// Moller-Trumbore over every face; O(F) per ray. Only for tests and tiny meshes.
class BruteForceRayCaster final : public RayCaster {
 public:
  explicit BruteForceRayCaster(TriangleMesh mesh) : mesh_(std::move(mesh)) {}
  std::optional<RayHit> intersect(const Ray& ray) const override;

 private:
  TriangleMesh mesh_;
};

}  // namespace csfa
