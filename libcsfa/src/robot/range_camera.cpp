#include "csfa/robot/range_camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "csfa/error.h"
#include "sensor/internal/beam_rig.h"

namespace csfa {

void validate(const RangeCameraOptions& o) {
  if (o.views > 64) throw ParameterError("avoid_views", "must be in [0, 64]");
  if (o.every > 1'000'000) throw ParameterError("avoid_view_every", "must be in [0, 1e6] probes");
  if (o.rays < 2 || o.rays > 1024) throw ParameterError("view_rays", "must be in [2, 1024]");
  if (!(o.fov > 0.0 && o.fov <= 170.0))
    throw ParameterError("view_fov", "must be in (0, 170] deg, got " + formatNumber(o.fov));
  if (!(o.range > 0.0 && o.range <= 1e5))
    throw ParameterError("view_range", "must be in (0, 1e5] mm, got " + formatNumber(o.range));
  if (!(o.noise >= 0.0 && o.noise <= 20.0))
    throw ParameterError("view_noise", "must be in [0, 20] mm, got " + formatNumber(o.noise));
  if (!(o.cell > 0.0 && o.cell <= 100.0))
    throw ParameterError("view_cell", "must be in (0, 100] mm, got " + formatNumber(o.cell));
}

std::vector<CameraView> cellViews(const Aabb& box, std::size_t views, double retract) {
  std::vector<CameraView> out;
  if (views == 0) return out;
  const Eigen::Vector3d c = 0.5 * (box.min + box.max);
  const double r = 0.5 * (box.max - box.min).norm();
  const double dist = std::max(2.0 * r, r + retract);
  out.push_back({c + Eigen::Vector3d(0.0, 0.0, dist), -Eigen::Vector3d::UnitZ()});
  for (std::size_t i = 1; i < views; ++i) {
    // Evenly in azimuth, alternately 45 deg above and 30 deg below the box centre.
    const double e = (i % 2 == 1 ? 45.0 : -30.0) * std::numbers::pi / 180.0;
    const double a = 2.0 * std::numbers::pi * static_cast<double>(i - 1) / static_cast<double>(views - 1);
    const Eigen::Vector3d dir(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    out.push_back({c + dist * dir, -dir});
  }
  return out;
}

RangeCamera::RangeCamera(const RayCaster& scene, const RangeCameraOptions& options, std::uint64_t seed)
    : scene_(scene), o_(options), rng_(internal::deriveSeed(seed, 0x72616e6765ULL)) {
  validate(options);
}

std::vector<Eigen::Vector3d> RangeCamera::view(const CameraView& v, std::vector<Eigen::Vector3d>* normals) {
  ++views_;
  const Eigen::Vector3d w = v.look.normalized(), u = w.unitOrthogonal(), t = w.cross(u);
  const double half = std::tan(0.5 * o_.fov * std::numbers::pi / 180.0);
  const std::size_t n = o_.rays;
  std::vector<Ray> rays;
  rays.reserve(n * n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const double x = half * (2.0 * (static_cast<double>(i) + 0.5) / static_cast<double>(n) - 1.0);
      const double y = half * (2.0 * (static_cast<double>(j) + 0.5) / static_cast<double>(n) - 1.0);
      rays.push_back({v.eye, (w + x * u + y * t).normalized(), o_.range});
    }
  std::vector<std::optional<RayHit>> hits(rays.size());
  scene_.intersectMany(rays, hits);
  std::vector<Eigen::Vector3d> at(rays.size());
  for (std::size_t k = 0; k < rays.size(); ++k) {
    if (!hits[k]) continue;
    const double e = o_.noise > 0.0 ? o_.noise * internal::boxMuller(rng_, haveSpare_, spare_) : 0.0;
    at[k] = rays[k].origin + (hits[k]->distance + e) * rays[k].direction;
  }
  const double spacing = 2.0 * half / static_cast<double>(n);  // ray spacing per mm of depth
  // The step from hit k to the hit of its neighbour (i + di, j + dj), when that one hits near in depth.
  const auto stepTo = [&](std::size_t i, std::size_t j, int di, int dj, Eigen::Vector3d& d) {
    const auto ni = static_cast<std::ptrdiff_t>(i) + di, nj = static_cast<std::ptrdiff_t>(j) + dj;
    if (ni < 0 || nj < 0 || ni >= static_cast<std::ptrdiff_t>(n) || nj >= static_cast<std::ptrdiff_t>(n))
      return false;
    const std::size_t k = i * n + j, m = static_cast<std::size_t>(ni) * n + static_cast<std::size_t>(nj);
    if (!hits[m]) return false;
    d = (at[m] - at[k]) * static_cast<double>(di + dj);  // signed so that the pair stays right-handed
    return d.norm() <= 4.0 * spacing * hits[k]->distance + 4.0 * o_.noise;
  };
  std::vector<Eigen::Vector3d> out;
  for (std::size_t k = 0; k < rays.size(); ++k) {
    if (!hits[k]) continue;
    const Eigen::Vector3d& p = at[k];
    const auto cellOf = [&](double x) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x / o_.cell)) + (1 << 20)) &
             0x1fffffULL;
    };
    const std::uint64_t key = cellOf(p.x()) | cellOf(p.y()) << 21 | cellOf(p.z()) << 42;
    if (!taken_.insert(key).second) continue;
    out.push_back(p);
    if (!normals) continue;
    const std::size_t i = k / n, j = k % n;
    Eigen::Vector3d a, b, normal = -rays[k].direction;
    if ((stepTo(i, j, 1, 0, a) || stepTo(i, j, -1, 0, a)) &&
        (stepTo(i, j, 0, 1, b) || stepTo(i, j, 0, -1, b))) {
      const Eigen::Vector3d c = a.cross(b);
      if (c.norm() > 0.0) normal = c.normalized();
    }
    if (normal.dot(-rays[k].direction) < 0.0) normal = -normal;
    normals->push_back(normal);
  }
  return out;
}

}  // namespace csfa
