#pragma once
// Embree 3 BVH over a TriangleMesh. Move-only; owns the RTCDevice and RTCScene (pimpl keeps Embree's
// headers out of this one). Embree's error callback is turned into BackendError.
#include <memory>

#include "csfa/raycast/ray_caster.h"

namespace csfa {

class EmbreeScene final : public RayCaster {
 public:
  explicit EmbreeScene(const TriangleMesh& mesh);
  ~EmbreeScene() override;
  EmbreeScene(EmbreeScene&&) noexcept;
  EmbreeScene& operator=(EmbreeScene&&) noexcept;
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  std::optional<RayHit> intersect(const Ray& ray) const override;
  void intersect3(const Ray (&rays)[3], std::optional<RayHit> (&hits)[3]) const override;
  // Packets of 16 (rtcIntersect16; the last one 4 or 8 wide when that covers it), lanes past the end
  // masked off.
  void intersectMany(std::span<const Ray> rays, std::span<std::optional<RayHit>> hits) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace csfa
