#include "planner/internal/crease_retry.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "csfa/error.h"
#include "csfa/geometry/tangent_frame.h"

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
  if (o.refine > 3)
    throw ParameterError("crease_refine", "must be in [0, 3], got " + std::to_string(o.refine));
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

// The fine step along a crease line, s = d / 2^N.
double alongStep(const CreaseRetryOptions& o, double step) {
  return std::ldexp(step, -static_cast<int>(o.refine));
}
// The walks along crease lines (planner/csfa.h, "Fine steps along the crease line").
constexpr double kMinTurnDeg = 20.0;        // faces whose normals differ by 20-155 degrees meet at a crease
constexpr double kMaxTurnDeg = 155.0;       // 150, the sharpest bend the ladders reach, and 5 for the error
                                            // of two measured normals (a 150-degree ridge reads 149.5-150.5)
constexpr double kAlongTurnDeg = 20.0;      // a walk's reading turned more than this from the last ends it
constexpr double kStraddleDeg = 3.0;        // a walk's reading this near a face's normal lies on that face
constexpr double kWalkPointsPerStep = 0.6;  // a walk ends at a reading within 0.6 s of another walk's
constexpr double kLineReach = 1.0;          // ... or more than this many d from its line
constexpr int kAncestors = 4;               // how far back a walk's start looks for the other face
constexpr int kFaceVotes = 10;              // readings sharing a normal bin that make it a face's normal
constexpr double kBinsPerUnit = 50.0;       // normal bins: components rounded to 1/50 (about 1 degree)
// How far inside a face a face-edge walk keeps its two near beams, mm: several times the error of
// the line's position that range noise of 0.01 mm puts there (about 0.002 rad of normal over up to
// 2 (a + d) = 16 mm: 0.03 mm), so the beams stay on the face.
constexpr double kEdgeMargin = 0.25;
double cosDeg(double deg) { return std::cos(deg * std::numbers::pi / 180.0); }
}  // namespace

CreaseRetries::CreaseRetries(const CreaseRetryOptions& options, double step, const Aabb& workspace)
    : options_(options),
      step_(step),
      points_(balls(fineRadius(options, step), workspace.grown(step))),
      poses_(balls(fineRadius(options, step), workspace.grown(2 * step))) {
  if (options.refine > 0) {
    along_ = balls(0.5 * alongStep(options, step), workspace.grown(2 * step));
    alongPoints_ = balls(kWalkPointsPerStep * alongStep(options, step), workspace.grown(2 * step));
    walked_ = balls(alongStep(options, step), workspace.grown(2 * step));
  }
}

CreaseRetries::~CreaseRetries() = default;

std::array<int, 3> CreaseRetries::normalBin(const Eigen::Vector3d& n) {
  return {int(std::lround(kBinsPerUnit * n.x())), int(std::lround(kBinsPerUnit * n.y())),
          int(std::lround(kBinsPerUnit * n.z()))};
}

std::size_t CreaseRetries::poseBalls() const {
  return poses_->occupiedLeaves() + (along_ ? along_->occupiedLeaves() : 0);
}

bool CreaseRetries::queueAlong(const Hypothesis& h, const RetryTag& tag) {
  if (!along_->occupy(h.point + step_ * h.normal)) return false;
  pending_.push_front(h);
  tags_[key(h.point)] = tag;
  return true;
}

std::optional<Hypothesis> creaseLinePose(const CreaseRetryOptions& o, double d, const Eigen::Vector3d& p,
                                         const Eigen::Vector3d& np, const Eigen::Vector3d& q,
                                         const Eigen::Vector3d& nq, Eigen::Vector3d& along,
                                         Eigen::Vector3d& onLine) {
  const double turn = std::acos(std::clamp(np.dot(nq), -1.0, 1.0));
  if (turn < kMinTurnDeg * std::numbers::pi / 180.0 || turn > kMaxTurnDeg * std::numbers::pi / 180.0)
    return std::nullopt;
  along = np.cross(nq).normalized();
  // The point of the line n_p . x = n_p . p, n_q . x = n_q . q nearest the chord's midpoint.
  Eigen::Matrix3d m;
  m.row(0) = np.transpose();
  m.row(1) = nq.transpose();
  m.row(2) = along.transpose();
  const Eigen::Vector3d x =
      m.fullPivLu().solve(Eigen::Vector3d(np.dot(p), nq.dot(q), along.dot(0.5 * (p + q))));
  onLine = x;
  const double near = 2.0 * (o.aperture + d);
  if (!x.allFinite() || (x - p).norm() > near || (x - q).norm() > near) return std::nullopt;
  // The bisector, and the sensor's target moved by half the beam spread's depth, into the part at a
  // convex crease (q bends away from n_p), out of it at a concave one, so the beams' ranges centre
  // on the stand-off.
  const Eigen::Vector3d bisector = (np + nq).normalized();
  const double depth = 0.5 * o.aperture * std::tan(0.5 * turn);
  const double side = (q - p).dot(np) < 0.0 ? -1.0 : 1.0;
  return Hypothesis{x + side * depth * bisector, bisector, -1};
}

Hypothesis faceEdgePose(const CreaseRetryOptions& o, const Eigen::Vector3d& onLine, const Eigen::Vector3d& n,
                        const Eigen::Vector3d& side, double margin) {
  const Eigen::Vector3d normal = n.normalized();
  Hypothesis h{onLine + (0.5 * o.aperture + margin) * side, normal, -1};
  // The tri-laser's beam k lies at roll + 120 k degrees in the tangent frame of the axis -n: beam 0
  // along `side`, away from the line, puts beams 1 and 2 a/2 nearer the line than the axis.
  const TangentFrame f = tangentFrame(-normal);
  h.roll = std::atan2(side.dot(f.y), side.dot(f.x));
  return h;
}

void CreaseRetries::startFaceWalks(const RetryTag& tag) {
  for (int f = 1; f >= 0; --f) {
    RetryTag t = tag;
    t.face = f;
    t.rung = 1;
    Hypothesis h = faceEdgePose(options_, tag.line, tag.faces[f], tag.sides[f], kEdgeMargin);
    h.parent = tag.parent;
    // Its reading would land at its target (the face is a plane there): near another walk's, not read.
    if (alongPoints_->occupied(h.point)) continue;
    queueAlong(h, t);
  }
}

void CreaseRetries::read(const Hypothesis& h, const std::optional<RetryTag>& tag,
                         std::span<const Eigen::Vector3d> points, std::span<const Eigen::Vector3d> normals) {
  const auto index = static_cast<std::int64_t>(points.size()) - 1;
  parentOf_.push_back(h.parent);
  fine_.push_back(tag && tag->along);
  if (!along_ || h.parent < 0) return;
  const Eigen::Vector3d& nr = normals[index];
  if (tag && tag->along) {
    // A reading whose footprint lies on one face has that face's normal: off the line, the walk ends.
    // One straddling the crease has a normal between them, the same all along a straight crease. A
    // face-edge walk's readings lie on its face.
    const double cosOff = cosDeg(kStraddleDeg);
    const bool onFace0 = nr.dot(tag->faces[0]) > cosOff, onFace1 = nr.dot(tag->faces[1]) > cosOff;
    const bool onItsPart = tag->face < 0 ? !onFace0 && !onFace1 : tag->face == 0 ? onFace0 : onFace1;
    // A reading more than d from the line cannot cover it: the line was guessed wrong or has ended.
    const Eigen::Vector3d off = points[index] - tag->line;
    const bool nearLine = (off - off.dot(tag->dir) * tag->dir).norm() <= kLineReach * step_;
    if (!onItsPart || !nearLine) return;
    if (tag->rung > 1 && nr.dot(normals[h.parent]) < cosDeg(kAlongTurnDeg)) return;
    // A reading near one of another walk's: that walk has been along this line already.
    if (!alongPoints_->occupy(points[index])) return;
    walked_->occupy(tag->line + off.dot(tag->dir) * tag->dir);
    const double s = alongStep(options_, step_);
    RetryTag t = *tag;
    t.parent = index;
    t.rung = tag->rung + 1;
    // From the line's first pose both ways, one after the other (the second queued goes first).
    if (tag->rung == 1) {
      t.dir = -tag->dir;
      queueAlong(Hypothesis{h.point + s * t.dir, h.normal, index, h.roll}, t);
      t.dir = tag->dir;
    }
    queueAlong(Hypothesis{h.point + s * t.dir, h.normal, index, h.roll}, t);
    return;
  }
  // Face normals: a plane's readings share one normal, read again and again; readings that straddle
  // a crease or lie on a curved surface scatter. A walk starts where the fill has crossed a crease from
  // one face to another: this reading's normal and an ancestor's a few steps back are face normals
  // that differ by kMinTurnDeg or more; the crease line is where their planes meet.
  const int votes = ++votes_[normalBin(nr)];
  // A crossing met before both faces had their votes waits until they have: a short face is read
  // from its far side before the fill crosses onto it, so its readings may all come too late.
  if (votes == kFaceVotes) startDeferredWalks(points, normals);
  bool deferred = false;
  std::int64_t a = h.parent;
  for (int k = 0; k < kAncestors && a >= 0; ++k, a = parentOf_[a]) {
    if (fine_[a] || normals[a].dot(nr) > cosDeg(kMinTurnDeg)) continue;
    if (votes < kFaceVotes || !isFace(normals[a])) {
      if (!deferred) deferred_.push_back({index, a});
      deferred = true;
      continue;
    }
    startWalk(a, index, points, normals);
    return;
  }
}

bool CreaseRetries::isFace(const Eigen::Vector3d& n) const {
  const auto it = votes_.find(normalBin(n));
  return it != votes_.end() && it->second >= kFaceVotes;
}

void CreaseRetries::startWalk(std::int64_t a, std::int64_t index, std::span<const Eigen::Vector3d> points,
                              std::span<const Eigen::Vector3d> normals) {
  RetryTag t;
  t.along = true;
  t.parent = index;
  Eigen::Vector3d line;
  std::optional<Hypothesis> start =
      creaseLinePose(options_, step_, points[a], normals[a], points[index], normals[index], t.dir, line);
  // A line walked there already (by a walk started from another crossing) is not walked again.
  if (!start || walked_->occupied(line)) return;
  start->parent = index;
  t.faces[0] = normals[a];
  t.faces[1] = normals[index];
  t.line = line;
  // In each face, across the line towards the face's reading.
  const Eigen::Vector3d at[2] = {points[a], points[index]};
  for (int f = 0; f < 2; ++f) {
    Eigen::Vector3d w = t.faces[f].cross(t.dir).normalized();
    if (w.dot(at[f] - line) < 0.0) w = -w;
    t.sides[f] = w;
  }
  // At a convex crease the straddling pose's target lies (a/2) tan(turn/2) inside the part, and its
  // reading as far from the line or farther (2.9 mm at a right angle, 4.3-5 mm at 120-150 degrees);
  // where that is more than a face-edge pose's a/2 + margin, the faces' edges are walked instead.
  const double turn = std::acos(std::clamp(normals[a].dot(normals[index]), -1.0, 1.0));
  const bool convex = (points[index] - points[a]).dot(normals[a]) < 0.0;
  if (convex && 0.5 * options_.aperture * std::tan(0.5 * turn) > 0.5 * options_.aperture + kEdgeMargin) {
    startFaceWalks(t);
    return;
  }
  queueAlong(*start, t);
}

void CreaseRetries::startDeferredWalks(std::span<const Eigen::Vector3d> points,
                                       std::span<const Eigen::Vector3d> normals) {
  std::size_t kept = 0;
  for (const Crossing& c : deferred_) {
    if (isFace(normals[c.at]) && isFace(normals[c.from]))
      startWalk(c.from, c.at, points, normals);
    else
      deferred_[kept++] = c;
  }
  deferred_.resize(kept);
}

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
