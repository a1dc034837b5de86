#include "csfa/robot/collision_model.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/detail/gjk_solver_indep.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include "csfa/error.h"
#include "robot/internal/advancement.h"

namespace csfa {

namespace {

// FCL's relative error bound: the reported distance d satisfies d_true <= d <= (1 + kRelErr) d_true,
// so the advancement steps by d / (1 + kRelErr).
constexpr double kRelErr = 0.1;

bool positiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

// Key points of the chain (header comment), in the base frame: P0 base, P1 frame 1, P2 shoulder end,
// P3 upper arm end, P4 elbow end, P5 forearm end, P6 frame 4, P7 frame 5, P8 flange, P9 TCP.
std::array<Eigen::Vector3d, 10> keyPoints(const Ur10e& robot, const JointVector& q, const ArmGeometry& g) {
  const std::array<Eigen::Isometry3d, 7> f = ur10eFrames(q);
  const auto z = [&](int i) { return Eigen::Vector3d(f[i].linear().col(2)); };
  const double s = g.shoulderOffset, e = g.shoulderOffset - g.elbowOffset;
  const Eigen::Isometry3d tcp = f[6] * robot.options().tool;
  return {f[0].translation(),
          f[1].translation(),
          f[1].translation() + s * z(1),
          f[2].translation() + s * z(2),
          f[2].translation() + e * z(2),
          f[3].translation() + e * z(3),
          f[4].translation(),
          f[5].translation(),
          f[6].translation(),
          tcp.translation()};
}

std::shared_ptr<fcl::CollisionGeometryd> shapeOf(const Capsule& c) {
  const double length = std::max((c.b - c.a).norm(), 1e-9);
  if (c.flat) return std::make_shared<fcl::Cylinderd>(c.radius, length);
  return std::make_shared<fcl::Capsuled>(c.radius, length);
}

// FCL shapes are centred on their local origin along local z.
fcl::Transform3d placementOf(const Capsule& c) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  const Eigen::Vector3d d = c.b - c.a;
  const double n = d.norm();
  if (n > 1e-12) t.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d / n).matrix();
  t.translation() = 0.5 * (c.a + c.b);
  return t;
}

// Lowest point of a body above the plane z = h, mm.
double floorDistance(const Capsule& c, double h) {
  if (!c.flat) return std::min(c.a.z(), c.b.z()) - h - c.radius;
  const Eigen::Vector3d d = (c.b - c.a).normalized();
  const double rim = c.radius * std::sqrt(std::max(0.0, 1.0 - d.z() * d.z()));
  return std::min(c.a.z(), c.b.z()) - h - rim;
}

}  // namespace

void validate(const ArmGeometry& g) {
  if (!positiveFinite(g.shoulderRadius) || !positiveFinite(g.elbowRadius) || !positiveFinite(g.wristRadius))
    throw ParameterError("link_radius", "link radii must be > 0 mm");
  if (!std::isfinite(g.shoulderOffset) || !std::isfinite(g.elbowOffset))
    throw ParameterError("link_offset", "must be finite");
  if (!(positiveFinite(g.headRadius) && g.headRadius <= 200.0))
    throw ParameterError("head_radius", "must be in (0, 200] mm, got " + formatNumber(g.headRadius));
  if (g.floor && !std::isfinite(*g.floor)) throw ParameterError("floor", "must be a finite height in mm");
  if (!positiveFinite(g.contactTolerance) || g.contactTolerance > 100.0)
    throw ParameterError("contact_tolerance", "must be in (0, 100] mm");
}

std::array<Capsule, kArmBodies> armBodies(const Ur10e& robot, const JointVector& q, const ArmGeometry& g) {
  const std::array<Eigen::Vector3d, 10> pb = keyPoints(robot, q, g);
  std::array<Eigen::Vector3d, 10> p;
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = robot.options().base * pb[i];
  const double rs = g.shoulderRadius, re = g.elbowRadius, rw = g.wristRadius;
  return {Capsule{p[0], p[1], rs, true, true},
          Capsule{p[1], p[2], rs},
          Capsule{p[2], p[3], rs},
          Capsule{p[3], p[4], re},
          Capsule{p[4], p[5], re},
          Capsule{p[5], p[6], rw},
          Capsule{p[6], p[7], rw},
          Capsule{p[7], p[8], rw},
          Capsule{p[8], p[9], g.headRadius, true}};
}

JointVector sweepRadii(const Ur10e& robot, const ArmGeometry& g) {
  // Segment lengths are rigid: read them at q = 0. Joint j's axis passes through: joint 1 P0, joint 2
  // P1, joint 3 frame 2's origin (|s| before P3), joint 4 frame 3's origin (|e| before P5), joint 5 P6,
  // joint 6 P7.
  const std::array<Eigen::Vector3d, 10> p = keyPoints(robot, JointVector::Zero(), g);
  const double rmax = std::max({g.shoulderRadius, g.elbowRadius, g.wristRadius, g.headRadius});
  const auto chainFrom = [&](std::size_t first) {
    double len = 0.0;
    for (std::size_t i = first; i + 1 < p.size(); ++i) len += (p[i + 1] - p[i]).norm();
    return len;
  };
  const double e = std::abs(g.shoulderOffset - g.elbowOffset);
  JointVector r;
  r << chainFrom(0), chainFrom(1), std::abs(g.shoulderOffset) + chainFrom(3), e + chainFrom(5), chainFrom(6),
      chainFrom(7);
  return r.array() + rmax;
}

std::array<JointVector, kArmBodies> bodySweepRadii(const Ur10e& robot, const ArmGeometry& g) {
  const std::array<Eigen::Vector3d, 10> p = keyPoints(robot, JointVector::Zero(), g);
  // Joint j's axis point: the key point it passes through (index) and the rigid offset before it.
  const std::array<std::size_t, 6> index = {0, 1, 3, 5, 6, 7};
  const std::array<double, 6> offset = {
      0.0, 0.0, std::abs(g.shoulderOffset), std::abs(g.shoulderOffset - g.elbowOffset), 0.0, 0.0};
  // The first body joint j moves (the ones before it lie on its axis or before it). q6 turns the head
  // about its own axis unless the tool is offset sideways from the flange axis.
  const bool axialTool = robot.options().tool.translation().head<2>().norm() < 1e-9;
  const std::array<std::size_t, 6> first = {1, 2, 4, 6, 7, axialTool ? kArmBodies : kArmBodies - 1};
  const std::array<double, kArmBodies> radius = {g.shoulderRadius, g.shoulderRadius, g.shoulderRadius,
                                                 g.elbowRadius,    g.elbowRadius,    g.wristRadius,
                                                 g.wristRadius,    g.wristRadius,    g.headRadius};
  std::array<JointVector, kArmBodies> r;
  for (std::size_t i = 0; i < kArmBodies; ++i) {
    r[i].setZero();
    for (std::size_t j = 0; j < 6; ++j) {
      if (i < first[j]) continue;
      double len = offset[j];
      for (std::size_t k = index[j]; k <= i; ++k) len += (p[k + 1] - p[k]).norm();
      r[i][static_cast<int>(j)] = len + radius[i];
    }
  }
  return r;
}

double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

namespace internal {

double boxDistance(const Eigen::Vector3d& amin, const Eigen::Vector3d& amax, const Eigen::Vector3d& bmin,
                   const Eigen::Vector3d& bmax) {
  const Eigen::Vector3d gap = (bmin - amax).cwiseMax(amin - bmax).cwiseMax(0.0);
  return gap.norm();
}

void bodyBox(const Capsule& c, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  Eigen::Vector3d grow = Eigen::Vector3d::Constant(c.radius);
  const Eigen::Vector3d d = c.b - c.a;
  // A flat end is a disc: along axis k it reaches r sqrt(1 - u_k^2) from the axis (u the unit axis).
  if (c.flat && d.norm() > 1e-12)
    grow = c.radius * (Eigen::Vector3d::Ones() - (d / d.norm()).cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
  lo = c.a.cwiseMin(c.b) - grow;
  hi = c.a.cwiseMax(c.b) + grow;
}

double pointBodyDistance(const Eigen::Vector3d& p, const Capsule& c) {
  if (!c.flat) return std::max(0.0, pointSegmentDistance(p, c.a, c.b) - c.radius);
  const Eigen::Vector3d ab = c.b - c.a;
  const double length = ab.norm();
  if (length < 1e-12) return std::max(0.0, (p - c.a).norm() - c.radius);
  const Eigen::Vector3d u = ab / length, ap = p - c.a;
  const double t = ap.dot(u);
  const double radial = std::max(0.0, (ap - t * u).norm() - c.radius);
  const double axial = t < 0.0 ? -t : std::max(0.0, t - length);
  if (axial == 0.0) return radial;  // beside the disc or the side: hypot's value, without its cost
  if (radial == 0.0) return axial;
  return std::hypot(axial, radial);
}

double boxBound(const Capsule& c, const Eigen::Vector3d& blo, const Eigen::Vector3d& bhi,
                const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const double box = boxDistance(blo, bhi, lo, hi);
  const double ball = pointBodyDistance(0.5 * (lo + hi), c) - 0.5 * (hi - lo).norm();
  return std::max({box, ball, 0.0});
}

namespace {

double bodyClearance(const Capsule& c, const ArmGeometry& g, const BodyDistance& obstacle) {
  const double d = obstacle.distance(c);
  return g.floor && !c.onFloor ? std::min(d, floorDistance(c, *g.floor)) : d;
}

// A lower bound of bodyClearance() (for the advancement, the reported d shrunk by the error bound).
double bodyLowerBound(const Capsule& c, const ArmGeometry& g, const BodyDistance& obstacle) {
  const double d = obstacle.lowerBound(c);
  return g.floor && !c.onFloor ? std::min(d, floorDistance(c, *g.floor)) : d;
}

MoveClearance referenceAdvance(const Ur10e& robot, const JointVector& from, const JointVector& to,
                               const ArmGeometry& g, const BodyDistance& obstacle) {
  const JointVector dq = to - from;
  const double sweep = dq.cwiseAbs().dot(sweepRadii(robot, g));  // S, mm per unit t
  const double shrink = 1.0 + obstacle.relErr();
  MoveClearance out{std::numeric_limits<double>::infinity(), false, 0};
  double t = 0.0;
  for (;;) {
    const double c = referenceClearance(armBodies(robot, from + t * dq, g), g, obstacle);
    ++out.samples;
    out.minClearance = std::min(out.minClearance, c);
    if (c < g.contactTolerance) out.contact = true;
    if (out.contact || t >= 1.0 || sweep <= 0.0) break;  // a contact settles the move
    t = std::min(1.0, t + std::max(c / shrink, g.contactTolerance) / sweep);
  }
  return out;
}

}  // namespace

double referenceClearance(const std::array<Capsule, kArmBodies>& bodies, const ArmGeometry& g,
                          const BodyDistance& obstacle) {
  double best = std::numeric_limits<double>::infinity();
  for (const Capsule& c : bodies) best = std::min(best, bodyClearance(c, g, obstacle));
  return std::max(best, 0.0);
}

double culledClearance(const std::array<Capsule, kArmBodies>& bodies, const ArmGeometry& g,
                       const BodyDistance& obstacle) {
  std::array<std::pair<double, std::size_t>, kArmBodies> order;
  for (std::size_t i = 0; i < kArmBodies; ++i) order[i] = {bodyLowerBound(bodies[i], g, obstacle), i};
  std::sort(order.begin(), order.end());
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [bound, i] : order) {
    if (bound >= best) break;  // no body from here on can be nearer
    best = std::min(best, bodyClearance(bodies[i], g, obstacle));
  }
  return std::max(best, 0.0);
}

MoveClearance advanceMove(const Ur10e& robot, const JointVector& from, const JointVector& to,
                          const ArmGeometry& g, const BodyDistance& obstacle, bool reference) {
  if (reference) return referenceAdvance(robot, from, to, g, obstacle);
  const JointVector dq = to - from;
  const std::array<JointVector, kArmBodies> radii = bodySweepRadii(robot, g);
  const double shrink = 1.0 + obstacle.relErr();
  // Per body: its sweep rate S_i, a lower bound on its clearance now, that bound when it was last
  // refreshed (anchor), and its distance when it was queried at this sample (fresh).
  std::array<double, kArmBodies> rate{}, bound{}, anchor{}, reported{};
  for (std::size_t i = 0; i < kArmBodies; ++i) rate[i] = dq.cwiseAbs().dot(radii[i]);
  MoveClearance out{std::numeric_limits<double>::infinity(), false, 0};
  double t = 0.0;
  for (bool firstSample = true;; firstSample = false) {
    const std::array<Capsule, kArmBodies> bodies = armBodies(robot, from + t * dq, g);
    ++out.samples;
    std::array<bool, kArmBodies> fresh{};
    for (std::size_t i = 0; i < kArmBodies; ++i)
      if (firstSample || bound[i] < 0.5 * anchor[i] || bound[i] < g.contactTolerance)
        bound[i] = anchor[i] = std::max(0.0, bodyLowerBound(bodies[i], g, obstacle));
    // The body with the smallest bound is queried until the smallest bound is one queried here.
    std::size_t k = 0;
    for (;;) {
      k = static_cast<std::size_t>(std::min_element(bound.begin(), bound.end()) - bound.begin());
      if (fresh[k]) break;
      reported[k] = std::max(0.0, bodyClearance(bodies[k], g, obstacle));
      bound[k] = anchor[k] = reported[k] / shrink;
      fresh[k] = true;
    }
    out.minClearance = std::min(out.minClearance, reported[k]);
    if (reported[k] < g.contactTolerance) out.contact = true;
    if (out.contact || t >= 1.0) break;  // a contact settles the move
    double dt = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < kArmBodies; ++i)
      if (rate[i] > 0.0) dt = std::min(dt, std::max(bound[i], g.contactTolerance) / rate[i]);
    if (!std::isfinite(dt)) break;  // nothing moves
    const double next = std::min(1.0, t + dt);
    for (std::size_t i = 0; i < kArmBodies; ++i) bound[i] -= rate[i] * (next - t);
    t = next;
  }
  return out;
}

}  // namespace internal

namespace {

// A box tree over the mesh's triangles (built once per obstacle), leaves of <= 4.
struct TriangleTree {
  struct Node {
    Eigen::Vector3d lo, hi;
    std::size_t begin = 0, end = 0;  // range of `order` (leaves)
    int left = -1, right = -1;
  };
  std::vector<Node> nodes;
  std::vector<std::size_t> order;
  std::vector<std::array<Eigen::Vector3d, 3>> tris;

  int build(const std::vector<Eigen::Vector3d>& centroid, std::size_t begin, std::size_t end) {
    Node n;
    n.lo = n.hi = tris[order[begin]][0];
    Eigen::Vector3d clo = centroid[order[begin]], chi = clo;
    for (std::size_t i = begin; i < end; ++i) {
      for (const Eigen::Vector3d& v : tris[order[i]]) {
        n.lo = n.lo.cwiseMin(v);
        n.hi = n.hi.cwiseMax(v);
      }
      clo = clo.cwiseMin(centroid[order[i]]);
      chi = chi.cwiseMax(centroid[order[i]]);
    }
    n.begin = begin;
    n.end = end;
    const int id = static_cast<int>(nodes.size());
    nodes.push_back(n);
    if (end - begin <= 4) return id;
    int axis = 0;
    (chi - clo).maxCoeff(&axis);
    const std::size_t mid = begin + (end - begin) / 2;
    const auto at = [&](std::size_t k) { return order.begin() + static_cast<std::ptrdiff_t>(k); };
    std::nth_element(at(begin), at(mid), at(end), [&](std::size_t a, std::size_t b) {
      return centroid[a][axis] != centroid[b][axis] ? centroid[a][axis] < centroid[b][axis] : a < b;
    });
    const int l = build(centroid, begin, mid), r = build(centroid, mid, end);
    nodes[static_cast<std::size_t>(id)].left = l;
    nodes[static_cast<std::size_t>(id)].right = r;
    return id;
  }
};

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Distance between segments p1q1 and p2q2 (Ericson 5.1.9).
double segmentSegmentDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                              const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= 1e-18 && e <= 1e-18) return r.norm();
  if (a <= 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

// Distance from segment pq to triangle t, mm (0 when the segment crosses it).
double segmentTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                               const std::array<Eigen::Vector3d, 3>& t) {
  const Eigen::Vector3d n = (t[1] - t[0]).cross(t[2] - t[0]);
  const double sp = n.dot(p - t[0]), sq = n.dot(q - t[0]);
  if (sp * sq < 0.0) {  // the ends lie on opposite sides of the plane: does it cross inside?
    const Eigen::Vector3d x = p + (sp / (sp - sq)) * (q - p);
    if ((closestOnTriangle(x, t[0], t[1], t[2]) - x).squaredNorm() < 1e-18) return 0.0;
  }
  double d = std::min((closestOnTriangle(p, t[0], t[1], t[2]) - p).norm(),
                      (closestOnTriangle(q, t[0], t[1], t[2]) - q).norm());
  for (int i = 0; i < 3; ++i) d = std::min(d, segmentSegmentDistance(p, q, t[i], t[(i + 1) % 3]));
  return d;
}

// Body to one triangle, mm (0 when they touch): exact for a capsule (segment to triangle less the
// radius), FCL's GJK for the flat-ended head.
double triangleDistance(const fcl::CollisionGeometryd& shape, const Capsule& c, const fcl::Transform3d& tf,
                        const std::array<Eigen::Vector3d, 3>& t) {
  if (!c.flat) return std::max(0.0, segmentTriangleDistance(c.a, c.b, t) - c.radius);
  thread_local const fcl::detail::GJKSolver_indep<double> solver;
  double d = 0.0;
  const bool apart =
      solver.shapeTriangleDistance(static_cast<const fcl::Cylinderd&>(shape), tf, t[0], t[1], t[2], &d);
  return apart ? std::max(d, 0.0) : 0.0;
}

// The true mesh: the culled check walks its own box tree, nearer children first, and stops a branch
// whose bound is within 10 % of the best distance found (so d <= 1.1 d_true); the reference asks FCL for
// the exact distance on its OBBRSS tree.
class MeshDistance : public internal::BodyDistance {
 public:
  MeshDistance(const fcl::CollisionObjectd& mesh, const TriangleTree& tree, bool exact)
      : mesh_(mesh), tree_(tree), exact_(exact) {}
  double distance(const Capsule& c) const override {
    if (exact_) {
      fcl::CollisionObjectd body(shapeOf(c), placementOf(c));
      fcl::DistanceRequestd request;
      request.gjk_solver_type = fcl::GST_INDEP;  // FCL's own GJK: several times faster than libccd here
      fcl::DistanceResultd result;
      return std::max(0.0, fcl::distance(&body, &mesh_, request, result));
    }
    const std::shared_ptr<fcl::CollisionGeometryd> shape = shapeOf(c);
    const fcl::Transform3d tf = placementOf(c);
    Eigen::Vector3d blo, bhi;
    internal::bodyBox(c, blo, bhi);
    const auto bound = [&](int n) {
      const TriangleTree::Node& node = tree_.nodes[static_cast<std::size_t>(n)];
      return internal::boxBound(c, blo, bhi, node.lo, node.hi);
    };
    return internal::nearestFirst(
        tree_.nodes, std::numeric_limits<double>::infinity(), kRelErr, bound,
        [&](std::size_t i) { return triangleDistance(*shape, c, tf, tree_.tris[tree_.order[i]]); });
  }
  double lowerBound(const Capsule& c) const override {
    Eigen::Vector3d lo, hi;
    internal::bodyBox(c, lo, hi);
    return internal::boxBound(c, lo, hi, tree_.nodes[0].lo, tree_.nodes[0].hi);
  }
  double relErr() const override { return kRelErr; }

 private:
  const fcl::CollisionObjectd& mesh_;
  const TriangleTree& tree_;
  bool exact_;
};

}  // namespace

struct ArmObstacle::Impl {
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> model;
  std::unique_ptr<fcl::CollisionObjectd> object;
  TriangleTree tree;
  MeshDistance distance(bool exact) const { return MeshDistance(*object, tree, exact); }
};

ArmObstacle::ArmObstacle(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ArmObstacle::ArmObstacle(ArmObstacle&&) noexcept = default;
ArmObstacle& ArmObstacle::operator=(ArmObstacle&&) noexcept = default;
ArmObstacle::~ArmObstacle() = default;

ArmObstacle ArmObstacle::fromMesh(const TriangleMesh& mesh) {
  if (mesh.faces.empty()) throw InputError("collision model: the mesh has no faces");
  auto impl = std::make_unique<Impl>();
  impl->model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Triangle> tris;
  tris.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces) tris.emplace_back(f[0], f[1], f[2]);
  impl->model->beginModel(static_cast<int>(tris.size()), static_cast<int>(mesh.vertices.size()));
  impl->model->addSubModel(mesh.vertices, tris);
  impl->model->endModel();
  impl->object = std::make_unique<fcl::CollisionObjectd>(impl->model, fcl::Transform3d::Identity());
  TriangleTree& tree = impl->tree;
  std::vector<Eigen::Vector3d> centroid;
  for (const auto& f : mesh.faces) {
    tree.tris.push_back({mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]});
    centroid.push_back((tree.tris.back()[0] + tree.tris.back()[1] + tree.tris.back()[2]) / 3.0);
  }
  tree.order.resize(tree.tris.size());
  std::iota(tree.order.begin(), tree.order.end(), std::size_t{0});
  tree.build(centroid, 0, tree.tris.size());
  return ArmObstacle(std::move(impl));
}

double ArmObstacle::clearance(const std::array<Capsule, kArmBodies>& bodies, const ArmGeometry& g) const {
  return internal::culledClearance(bodies, g, impl_->distance(false));
}

double ArmObstacle::clearance(const Ur10e& robot, const JointVector& q, const ArmGeometry& g) const {
  return clearance(armBodies(robot, q, g), g);
}

double ArmObstacle::clearance(const Capsule& body, const ArmGeometry& g) const {
  return std::max(0.0, internal::bodyClearance(body, g, impl_->distance(false)));
}

MoveClearance ArmObstacle::checkMove(const Ur10e& robot, const JointVector& from, const JointVector& to,
                                     const ArmGeometry& g, const MoveCheckOptions& options) const {
  return internal::advanceMove(robot, from, to, g, impl_->distance(options.reference), options.reference);
}

ScanCollisions checkMoves(const ArmObstacle& obstacle, const Ur10e& robot,
                          const std::vector<RobotMove>& moves, const ArmGeometry& geometry,
                          const MoveCheckOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  ScanCollisions out;
  out.minClearance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < moves.size(); ++i) {
    const JointVector& from = i == 0 ? moves[0].q : moves[i - 1].q;
    const MoveClearance m = obstacle.checkMove(robot, from, moves[i].q, geometry, options);
    out.samples += m.samples;
    out.minClearance = std::min(out.minClearance, m.minClearance);
    if (m.contact) {
      ++out.collisions;
      out.collidingMoves.push_back(i);
    }
    if (moves[i].probe >= 0 && obstacle.clearance(robot, moves[i].q, geometry) < geometry.contactTolerance)
      out.contactProbes.push_back(moves[i].probe);
  }
  std::sort(out.contactProbes.begin(), out.contactProbes.end());
  out.contactProbes.erase(std::unique(out.contactProbes.begin(), out.contactProbes.end()),
                          out.contactProbes.end());
  out.measuringContacts = out.contactProbes.size();
  if (moves.empty()) out.minClearance = 0.0;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace csfa
