#include "csfa/sensor/tri_laser.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>

#include "csfa/error.h"
#include "csfa/geometry/tangent_frame.h"
#include "sensor/internal/sensor_state.h"

namespace csfa {

void validate(const TriLaserOptions& o) {
  auto bad = [](const std::string& what) { throw ParameterError(what); };
  if (!(o.beamRadius > 0.0 && o.beamRadius <= 100.0))
    bad("--beam-radius must be in (0, 100] mm, got " + std::to_string(o.beamRadius));
  if (!(o.standoff > 0.0 && std::isfinite(o.standoff)))
    bad("sensor stand-off must be a positive number of mm, got " + std::to_string(o.standoff));
  if (!(o.minRange >= 0.0 && o.minRange <= o.standoff))
    bad("sensor minimum range must be in [0, stand-off], got " + std::to_string(o.minRange));
  if (!(o.maxRange >= o.standoff && std::isfinite(o.maxRange)))
    bad("sensor maximum range must be >= stand-off, got " + std::to_string(o.maxRange));
  if (!(o.noiseSigma >= 0.0 && o.noiseSigma <= 1.0))
    bad("--noise must be in [0, 1] mm, got " + std::to_string(o.noiseSigma));
}

std::array<Eigen::Vector3d, 3> beamOffsets(const Eigen::Vector3d& axis, double r) {
  const TangentFrame f = tangentFrame(axis);
  // cos / sin of t = 0, 120, 240 degrees, evaluated once (the same expressions, so the same bits).
  struct Angles {
    double c[3], s[3];
  };
  static const Angles a = [] {
    Angles out{};
    for (int k = 0; k < 3; ++k) {
      const double t = 2.0 * std::numbers::pi * k / 3.0;
      out.c[k] = std::cos(t);
      out.s[k] = std::sin(t);
    }
    return out;
  }();
  std::array<Eigen::Vector3d, 3> out;
  for (int k = 0; k < 3; ++k) out[k] = r * (a.c[k] * f.x + a.s[k] * f.y);
  return out;
}

TriLaser::TriLaser(const RayCaster& caster, const TriLaserOptions& options)
    : caster_(caster), options_(options), rng_(options.seed) {
  validate(options_);
}

std::string TriLaser::saveState() const {
  internal::StateWriter w;
  w.tag("trilaser");
  w.rng(rng_);
  w.u64(haveSpare_ ? 1 : 0);
  w.f64(spare_);
  return w.str();
}

void TriLaser::restoreState(const std::string& state) {
  internal::StateReader r(state);
  r.tag("trilaser");
  r.rng(rng_);
  haveSpare_ = r.u64() != 0;
  spare_ = r.f64();
  r.finish();
}

// Box-Muller on the raw 64-bit stream, so readings are identical across standard libraries.
double TriLaser::gaussian() {
  if (haveSpare_) {
    haveSpare_ = false;
    return spare_;
  }
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53
  double u1 = 0.0;
  while (u1 <= 0.0) u1 = static_cast<double>(rng_() >> 11) * kScale;
  const double u2 = static_cast<double>(rng_() >> 11) * kScale;
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  spare_ = radius * std::sin(angle);
  haveSpare_ = true;
  return radius * std::cos(angle);
}

std::optional<Measurement> TriLaser::measure(const SensorPose& pose) {
  const Eigen::Vector3d axis = pose.axis.normalized();
  const auto offsets = beamOffsets(axis, options_.beamRadius);
  Ray rays[3];
  for (int k = 0; k < 3; ++k) rays[k] = Ray{pose.origin + offsets[k], axis, options_.maxRange + 1.0};
  std::optional<RayHit> hits[3];
  caster_.intersect3(rays, hits);

  for (const auto& hit : hits)
    if (!hit) return std::nullopt;
  // Three noise draws per reading whatever the ranges, so the noise stream depends only on which
  // poses saw the surface at all.
  Eigen::Vector3d p[3];
  bool inRange = true;
  for (int k = 0; k < 3; ++k) {
    const double noise = options_.noiseSigma > 0.0 ? options_.noiseSigma * gaussian() : 0.0;
    const double range = hits[k]->distance + noise;
    inRange = inRange && range >= options_.minRange && range <= options_.maxRange;
    p[k] = rays[k].origin + range * axis;
  }
  if (!inRange) return std::nullopt;
  Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]);
  const double len = n.norm();
  if (!(len > 0.0)) return std::nullopt;
  n /= len;
  if (n.dot(axis) > 0.0) n = -n;
  const double denom = n.dot(axis);
  if (std::abs(denom) < 1e-9) return std::nullopt;
  // Tool axis origin + s axis meets the plane n.(x - p0) = 0.
  const double s = n.dot(p[0] - pose.origin) / denom;
  return Measurement{pose.origin + s * axis, n};
}

}  // namespace csfa
