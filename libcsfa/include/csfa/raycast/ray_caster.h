#pragma once
// The seam between the simulated sensor and the geometry: anything that can shoot a ray at a surface.
// EmbreeScene is the fast implementation; BruteForceRayCaster is the test oracle.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <span>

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
  // Many rays at once, hits[i] for rays[i] (hits.size() >= rays.size()): what intersect() reports for
  // each, bit for bit. The default loops over intersect(); EmbreeScene traces packets of up to 16 rays,
  // which pays when the rays are coherent (the speculative casts of the tri-laser, sensor/tri_laser.h).
  virtual void intersectMany(std::span<const Ray> rays, std::span<std::optional<RayHit>> hits) const {
    for (std::size_t i = 0; i < rays.size(); ++i) hits[i] = intersect(rays[i]);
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
