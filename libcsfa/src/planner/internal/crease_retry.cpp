#include "planner/internal/crease_retry.h"

#include <cmath>
#include <numbers>
#include <vector>

#include "csfa/error.h"

namespace csfa {

void validate(const CreaseRetryOptions& o) {
  if (o.halvings > 6)
    throw ParameterError("crease_halvings", "must be in [0, 6], got " + std::to_string(o.halvings));
  if (!(o.tiltDeg >= 0.0 && o.tiltDeg <= 80.0))
    throw ParameterError("crease_tilt", "must be in [0, 80] degrees, got " + formatNumber(o.tiltDeg));
  if (!(o.aperture > 0.0 && o.aperture <= 100.0))
    throw ParameterError("crease_aperture", "must be in (0, 100] mm, got " + formatNumber(o.aperture));
  if (!(o.sharpDeg > 0.0 && o.sharpDeg <= 180.0))
    throw ParameterError("crease_sharp", "must be in (0, 180] degrees, got " + formatNumber(o.sharpDeg));
  if (o.enabled && o.halvings == 0 && o.tiltDeg == 0.0)
    throw ParameterError("crease_halvings", "crease retries need halvings > 0 or a tilt > 0");
}

namespace {
// The tilts of the tilted rungs, in order, degrees: +theta, -theta, +2 theta, -2 theta, ... with the
// convex ones (+) up to kMaxConvexTilt and the concave ones (-) up to kMaxConcaveTilt.
constexpr double kMaxConvexTilt = 135.0;  // a convex bend of up to 150 degrees
constexpr double kMaxConcaveTilt = 90.0;  // past 90 degrees a concave bend hides a face anyway
std::vector<double> tilts(const CreaseRetryOptions& o) {
  std::vector<double> out;
  if (!(o.tiltDeg > 0.0)) return out;
  for (int k = 1; k * o.tiltDeg <= kMaxConvexTilt + 1e-9; ++k) {
    out.push_back(k * o.tiltDeg);
    if (k * o.tiltDeg <= kMaxConcaveTilt + 1e-9) out.push_back(-k * o.tiltDeg);
  }
  return out;
}
}  // namespace

// Two tilts (+-theta) aimed at the half step, then the aimed ones.
std::size_t maxRetriesPerProbe(const CreaseRetryOptions& o) {
  if (!o.enabled) return 0;
  const std::size_t aimed = tilts(o).size();
  return o.halvings + (aimed > 0 ? 2 + aimed : 0);
}

namespace internal {

std::optional<Rung> ladderRung(const CreaseRetryOptions& o, double d, const Eigen::Vector3d& p,
                               const Eigen::Vector3d& n, const Eigen::Vector3d& t, int rung) {
  const int h = static_cast<int>(o.halvings);
  if (rung < 1 || rung > static_cast<int>(maxRetriesPerProbe(o))) return std::nullopt;
  if (rung <= h) return Rung{p + std::ldexp(d, -rung) * t, n, RetryKind::Shorter};
  // The crease is guessed one aperture a ahead of p (p read with its footprint on the first face, the
  // step of d / 2^H did not); the second face, bent by theta (> 0 convex, away from n; < 0 concave),
  // runs from there along b = cos(theta) t - sin(theta) n with normal cos(theta) n + sin(theta) t. The
  // retry aims a + d / 2 along it, so that the whole footprint lies on that face.
  if (rung <= h + 2) {
    // Looking at the crease itself from over the first face: a reading whose footprint straddles
    // the crease, a point near the crease line.
    const double theta = (rung == h + 1 ? 1.0 : -1.0) * o.tiltDeg * std::numbers::pi / 180.0;
    const Eigen::Vector3d normal = (std::cos(theta) * n + std::sin(theta) * t).normalized();
    return Rung{p + 0.5 * d * t, normal, RetryKind::Tilted};
  }
  const double theta = tilts(o)[rung - h - 3] * std::numbers::pi / 180.0;
  const Eigen::Vector3d b = std::cos(theta) * t - std::sin(theta) * n;
  const Eigen::Vector3d normal = (std::cos(theta) * n + std::sin(theta) * t).normalized();
  const Eigen::Vector3d crease = p + o.aperture * t;
  return Rung{crease + (o.aperture + 0.5 * d) * b, normal, RetryKind::Tilted};
}

namespace {
double fineRadius(const CreaseRetryOptions& o, double step) {
  return std::ldexp(step, -static_cast<int>(o.halvings) - 1);
}
std::unique_ptr<VisitedMemory> balls(double radius, const Aabb& box) {
  MemoryOptions m;
  m.backend = MemoryBackend::Proximity;
  m.radius = radius;
  m.leafWidth = radius;
  m.workspace = box;
  return makeVisitedMemory(m);
}
}  // namespace

CreaseRetries::CreaseRetries(const CreaseRetryOptions& options, double step, const Aabb& workspace)
    : options_(options),
      step_(step),
      points_(balls(fineRadius(options, step), workspace.grown(step))),
      poses_(balls(fineRadius(options, step), workspace.grown(2 * step))) {}

CreaseRetries::~CreaseRetries() = default;

bool CreaseRetries::queue(std::int64_t parent, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                          const Eigen::Vector3d& t, int rung) {
  for (;; ++rung) {
    const std::optional<Rung> r = ladderRung(options_, step_, p, n, t, rung);
    if (!r) return false;
    if (points_->occupied(r->point)) continue;  // already measured there
    // The pose (q, n) as the point q + d n: a ball there is this retry's, taken once.
    if (!poses_->occupy(r->point + step_ * r->normal)) continue;
    const Hypothesis h{r->point, r->normal, parent};
    pending_.push_back(h);
    tags_[key(h.point)] = RetryTag{parent, t, rung};
    return true;
  }
}

Hypothesis CreaseRetries::pop() {
  Hypothesis h = pending_.front();
  pending_.pop_front();
  return h;
}

void CreaseRetries::putBack(const Hypothesis& h) { pending_.push_front(h); }

bool CreaseRetries::isRetry(const Hypothesis& h) const { return tags_.count(key(h.point)) > 0; }

std::optional<RetryTag> CreaseRetries::take(const Hypothesis& h) {
  const auto it = tags_.find(key(h.point));
  if (it == tags_.end()) return std::nullopt;
  const RetryTag tag = it->second;
  tags_.erase(it);
  return tag;
}

void CreaseRetries::measured(const Eigen::Vector3d& p) { points_->occupy(p); }

}  // namespace internal
}  // namespace csfa
