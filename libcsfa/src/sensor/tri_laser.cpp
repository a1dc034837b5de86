#include "csfa/sensor/tri_laser.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include "csfa/error.h"
#include "csfa/geometry/tangent_frame.h"
#include "csfa/geometry/unit_vector.h"
#include "sensor/internal/beam_rig.h"
#include "sensor/internal/normal_stream.h"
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

std::array<Eigen::Vector3d, 3> beamOffsets(const Eigen::Vector3d& axis, double r, double roll) {
  if (roll == 0.0) return beamOffsets(axis, r);
  const TangentFrame f = tangentFrame(axis);
  std::array<Eigen::Vector3d, 3> out;
  for (int k = 0; k < 3; ++k) {
    const double t = roll + 2.0 * std::numbers::pi * k / 3.0;
    out[k] = r * (std::cos(t) * f.x + std::sin(t) * f.y);
  }
  return out;
}

TriLaser::TriLaser(const RayCaster& caster, const TriLaserOptions& options)
    : caster_(caster), options_(options) {
  validate(options_);
  noise_ = std::make_unique<internal::NormalStream>(options_.seed);
}

TriLaser::~TriLaser() = default;

std::string TriLaser::saveState() const {
  internal::StateWriter w;
  w.tag("trilaser");
  noise_->save(w);
  return w.str();
}

void TriLaser::restoreState(const std::string& state) {
  internal::StateReader r(state);
  r.tag("trilaser");
  noise_->restore(r);
  r.finish();
}

void TriLaser::beams(const SensorPose& pose, Ray (&rays)[3], Eigen::Vector3d& axis) const {
  axis = unitVector(pose.axis);
  const auto offsets = beamOffsets(axis, options_.beamRadius, pose.roll);
  for (int k = 0; k < 3; ++k) rays[k] = Ray{pose.origin + offsets[k], axis, options_.maxRange + 1.0};
}

namespace {
constexpr std::size_t kAheadSlots = std::size_t{1} << 12;  // speculative casts kept, direct-mapped
static_assert(kAheadSlots == std::size_t{1} << (64 - 52));

bool samePose(const SensorPose& a, const SensorPose& b) {
  return std::memcmp(a.origin.data(), b.origin.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.axis.data(), b.axis.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(&a.roll, &b.roll, sizeof(double)) == 0;
}
}  // namespace

std::size_t TriLaser::slotOf(const SensorPose& pose) {
  std::uint64_t h = 0;
  for (int k = 0; k < 3; ++k) {
    std::uint64_t bits;
    std::memcpy(&bits, pose.origin.data() + k, sizeof bits);
    h = (h ^ bits) * 0x9E3779B97F4A7C15ull;
  }
  return static_cast<std::size_t>(h >> 52);  // the top 12 bits: they depend on every input bit
}

void TriLaser::prefetch(std::span<const SensorPose> poses) {
  if (!options_.speculative || poses.empty()) return;
  if (ahead_.empty()) ahead_.resize(kAheadSlots);
  aheadRays_.resize(3 * poses.size());
  aheadHits_.resize(3 * poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Ray rays[3];
    Eigen::Vector3d axis;
    beams(poses[i], rays, axis);
    std::copy(rays, rays + 3, aheadRays_.begin() + 3 * i);
  }
  caster_.intersectMany(aheadRays_, aheadHits_);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Ahead& a = ahead_[slotOf(poses[i])];
    if (a.full) ++stats_.evicted;
    a.pose = poses[i];
    a.full = true;
    a.hit = 0;
    for (int k = 0; k < 3; ++k) {
      const std::optional<RayHit>& h = aheadHits_[3 * i + k];
      a.distance[k] = h ? h->distance : 0.0;
      if (h) a.hit |= std::uint8_t(1u << k);
    }
    ++stats_.cast;
  }
}

std::optional<Measurement> TriLaser::measure(const SensorPose& pose) {
  Ray rays[3];
  Eigen::Vector3d axis;
  beams(pose, rays, axis);
  std::optional<RayHit> hits[3];
  Ahead* a = ahead_.empty() ? nullptr : &ahead_[slotOf(pose)];
  if (a && a->full && samePose(a->pose, pose)) {
    a->full = false;
    ++stats_.used;
    for (int k = 0; k < 3; ++k)
      if (a->hit >> k & 1u) hits[k] = RayHit{a->distance[k], Eigen::Vector3d::Zero(), 0};
  } else {
    caster_.intersect3(rays, hits);
  }

  for (const auto& hit : hits)
    if (!hit) return std::nullopt;
  // Three noise draws per reading whatever the ranges, so the noise stream depends only on which
  // poses saw the surface at all.
  Eigen::Vector3d p[3];
  bool inRange = true;
  for (int k = 0; k < 3; ++k) {
    const double noise = options_.noiseSigma > 0.0 ? options_.noiseSigma * noise_->next() : 0.0;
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
