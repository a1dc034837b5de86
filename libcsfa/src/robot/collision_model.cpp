#include "csfa/robot/collision_model.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "csfa/error.h"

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

double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

struct ArmObstacle::Impl {
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> model;
  std::unique_ptr<fcl::CollisionObjectd> object;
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
  return ArmObstacle(std::move(impl));
}

double ArmObstacle::clearance(const std::array<Capsule, kArmBodies>& bodies, const ArmGeometry& g) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Capsule& c : bodies) {
    if (g.floor && !c.onFloor) best = std::min(best, floorDistance(c, *g.floor));
    fcl::CollisionObjectd body(shapeOf(c), placementOf(c));
    fcl::DistanceRequestd request;
    request.gjk_solver_type = fcl::GST_INDEP;  // FCL's own GJK: several times faster than libccd here
    request.rel_err = kRelErr;                 // prune the BVH: the distance is within kRelErr of true
    fcl::DistanceResultd result;
    const double d = fcl::distance(&body, impl_->object.get(), request, result);
    best = std::min(best, d);
  }
  return std::max(best, 0.0);
}

double ArmObstacle::clearance(const Ur10e& robot, const JointVector& q, const ArmGeometry& g) const {
  return clearance(armBodies(robot, q, g), g);
}

MoveClearance ArmObstacle::checkMove(const Ur10e& robot, const JointVector& from, const JointVector& to,
                                     const ArmGeometry& g) const {
  const JointVector dq = to - from;
  const double sweep = dq.cwiseAbs().dot(sweepRadii(robot, g));  // S, mm per unit t
  MoveClearance out{std::numeric_limits<double>::infinity(), false, 0};
  double t = 0.0;
  for (;;) {
    const double c = clearance(robot, from + t * dq, g);
    ++out.samples;
    out.minClearance = std::min(out.minClearance, c);
    if (c < g.contactTolerance) out.contact = true;
    if (out.contact || t >= 1.0 || sweep <= 0.0) break;  // a contact settles the move
    t = std::min(1.0, t + std::max(c / (1.0 + kRelErr), g.contactTolerance) / sweep);
  }
  return out;
}

ScanCollisions checkMoves(const ArmObstacle& obstacle, const Ur10e& robot,
                          const std::vector<RobotMove>& moves, const ArmGeometry& geometry) {
  const auto t0 = std::chrono::steady_clock::now();
  ScanCollisions out;
  out.minClearance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < moves.size(); ++i) {
    const JointVector& from = i == 0 ? moves[0].q : moves[i - 1].q;
    const MoveClearance m = obstacle.checkMove(robot, from, moves[i].q, geometry);
    out.samples += m.samples;
    out.minClearance = std::min(out.minClearance, m.minClearance);
    if (m.contact) {
      ++out.collisions;
      out.collidingMoves.push_back(i);
    }
  }
  if (moves.empty()) out.minClearance = 0.0;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace csfa
