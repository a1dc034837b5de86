// The motion policy's rules beyond least motion: the paper's convex-part rule on a sphere and a bowl
// (hand-checkable geometry), joint centring, and the default motion limit resolved from the step.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/robot/motion_policy.h"
#include "csfa/robot/robot_setup.h"
#include "csfa/scan/simulated_scan.h"

namespace csfa {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The sensor pose over a sphere of radius r about the origin at polar angle theta (in the x-z plane),
// seen from outside (normal outwards) or from inside (a bowl: normal towards the centre).
SensorPose onSphere(double r, double theta, double standoff, bool inside) {
  const Eigen::Vector3d u(std::sin(theta), 0.0, inside ? -std::cos(theta) : std::cos(theta));
  const Eigen::Vector3d n = inside ? Eigen::Vector3d(-u) : u;
  return poseFor({r * u, n, -1}, standoff);
}

// Distance from the origin to the segment a-b.
double segmentDistanceToOrigin(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp(-a.dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab).norm();
}

TEST(ConvexRule, OnASphereTheDescentAlongTheNormalIsBoundedByTheStandoff) {
  // R = 50 mm, s = 30 mm: from the pole, the sensor origin at polar angle theta descends by
  // (R + s)(1 - cos theta) along the pole's normal: 23.4 mm at 45 deg (admitted), 40 mm at 60 deg
  // (rejected); the bound is cos theta = R / (R + s) = 0.625, theta = 51.3 deg.
  const double r = 50.0, s = 30.0;
  const SensorPose from = onSphere(r, 0.0, s, false);
  EXPECT_NEAR(convexRuleMotion(from, onSphere(r, 45 * kDeg, s, false)), -80.0 * (1.0 - std::sqrt(0.5)), 1e-9);
  EXPECT_NEAR(convexRuleMotion(from, onSphere(r, 60 * kDeg, s, false)), -40.0, 1e-9);
  EXPECT_TRUE(convexRuleAdmits(from, onSphere(r, 45 * kDeg, s, false), s));
  EXPECT_FALSE(convexRuleAdmits(from, onSphere(r, 60 * kDeg, s, false), s));
  const double bound = std::acos(r / (r + s));
  EXPECT_TRUE(convexRuleAdmits(from, onSphere(r, bound - 1e-6, s, false), s));
  EXPECT_FALSE(convexRuleAdmits(from, onSphere(r, bound + 1e-6, s, false), s));
  // Why the rule is safe on a convex part: every admitted move's straight path clears the sphere, from
  // any current point (the rule is rotation invariant: test from an oblique one too).
  for (const double at : {0.0, 70 * kDeg}) {
    const SensorPose a = onSphere(r, at, s, false);
    for (double t = -kPi; t <= kPi; t += 0.5 * kDeg) {
      const SensorPose b = onSphere(r, at + t, s, false);
      if (convexRuleAdmits(a, b, s)) {
        EXPECT_GE(segmentDistanceToOrigin(a.origin, b.origin), r) << t / kDeg;
      }
    }
  }
  // A step of the scan (d = 6 mm) on this sphere is admitted; the far side of the sphere is not.
  EXPECT_TRUE(convexRuleAdmits(from, onSphere(r, 6.0 / r, s, false), s));
  EXPECT_FALSE(convexRuleAdmits(from, onSphere(r, kPi, s, false), s));
}

TEST(ConvexRule, InABowlTheRiseAlongTheNormalIsBoundedTheSameWay) {
  // Inside a hemisphere of R = 100 mm, s = 30 mm: the sensor origins lie on the sphere of R - s = 70 mm
  // and a move from the bottom to polar angle theta rises by (R - s)(1 - cos theta) along the bottom's
  // normal (+z): 20.5 mm at 45 deg (admitted), 35 mm at 60 deg (rejected); the bound is
  // cos theta = (R - 2 s) / (R - s) = 4 / 7, theta = 55.2 deg.
  const double r = 100.0, s = 30.0;
  const SensorPose from = onSphere(r, 0.0, s, true);
  EXPECT_LT((from.origin - Eigen::Vector3d(0, 0, -70)).norm(), 1e-12);
  EXPECT_NEAR(convexRuleMotion(from, onSphere(r, 45 * kDeg, s, true)), 70.0 * (1.0 - std::sqrt(0.5)), 1e-9);
  EXPECT_NEAR(convexRuleMotion(from, onSphere(r, 60 * kDeg, s, true)), 35.0, 1e-9);
  EXPECT_TRUE(convexRuleAdmits(from, onSphere(r, 45 * kDeg, s, true), s));
  EXPECT_FALSE(convexRuleAdmits(from, onSphere(r, 60 * kDeg, s, true), s));
  const double bound = std::acos((r - 2.0 * s) / (r - s));
  EXPECT_TRUE(convexRuleAdmits(from, onSphere(r, bound - 1e-6, s, true), s));
  EXPECT_FALSE(convexRuleAdmits(from, onSphere(r, bound + 1e-6, s, true), s));
  // Across the bowl (rim to rim) the motion along the rim's normal is 2 (R - s) = 140 mm: rejected.
  const SensorPose rim = onSphere(r, -90 * kDeg, s, true);
  EXPECT_NEAR(convexRuleMotion(rim, onSphere(r, 90 * kDeg, s, true)), 140.0, 1e-9);
  EXPECT_FALSE(convexRuleAdmits(rim, onSphere(r, 90 * kDeg, s, true), s));
}

struct SphereScan {
  SimulatedScanOptions scan;
  SphereScan() {
    scan.step = 6.0;
    scan.kappa = 1.0 / 60.0;
    scan.sensor.beams.noiseSigma = 0.0;
    scan.evaluate = false;
    scan.robot.model = "ur10e";
    scan.robot.base = Eigen::Isometry3d(Eigen::Translation3d(-650.0, 0.0, -300.0));
    scan.robot.motionLimit = 0.0;  // the rule alone
    scan.robot.motion.convexRule = true;
  }
};

TEST(ConvexRule, EveryStepOfAScanOfASphereKeepsTheRule) {
  const TriangleMesh mesh = meshes::sphere(60.0);
  SphereScan s;
  const SimulatedScan out = simulateScan(mesh, s.scan);
  const RobotScanReport& r = *out.robot;
  ASSERT_TRUE(r.startReachable);
  EXPECT_GT(r.convexRejections, 0u);  // the depth-first order jumps back across the sphere
  EXPECT_GT(r.transits, 0u);
  std::size_t steps = 0;
  const double standoff = s.scan.sensor.beams.standoff;
  for (std::size_t i = 1; i < r.moves.size(); ++i) {
    const RobotMove& m = r.moves[i];
    if (m.kind != MoveKind::Step && m.kind != MoveKind::PushBackPick) continue;
    // The previous move reached the previous target (or the start): both poses are the probes'.
    const RobotMove& prev = r.moves[i - 1];
    const SensorPose to = out.scan.probe(static_cast<std::size_t>(m.probe)).pose;
    const SensorPose from = prev.probe >= 0 ? out.scan.probe(static_cast<std::size_t>(prev.probe)).pose
                                            : poseFor(out.start, standoff);
    EXPECT_LE(std::abs(convexRuleMotion(from, to)), standoff + 1e-9) << i;
    ++steps;
  }
  EXPECT_GT(steps, r.moves.size() / 2);
  // Without the rule the same scan makes direct moves the rule forbids.
  s.scan.robot.motion.convexRule = false;
  const SimulatedScan free = simulateScan(mesh, s.scan);
  std::size_t broken = 0;
  for (std::size_t i = 2; i < free.robot->moves.size(); ++i) {
    const RobotMove& m = free.robot->moves[i];
    const RobotMove& prev = free.robot->moves[i - 1];
    if (m.probe < 0 || prev.probe < 0) continue;
    broken += !convexRuleAdmits(free.scan.probe(static_cast<std::size_t>(prev.probe)).pose,
                                free.scan.probe(static_cast<std::size_t>(m.probe)).pose, standoff);
  }
  EXPECT_GT(broken, 0u);
  EXPECT_EQ(free.robot->convexRejections, 0u);
}

TEST(JointCentring, TheTermIsZeroAtTheCentreAndTheHalfWidthAtALimit) {
  const JointVector lo = JointVector::Constant(-2 * kPi), hi = JointVector::Constant(2 * kPi);
  const JointVector w = JointVector::Ones();
  EXPECT_DOUBLE_EQ(centringCost(JointVector::Zero(), w, lo, hi), 0.0);
  JointVector q = JointVector::Zero();
  q[3] = 2 * kPi;  // joint 4 at its upper limit: w_4 h_4 = 2 pi
  EXPECT_NEAR(centringCost(q, w, lo, hi), 2 * kPi, 1e-12);
  q[3] = -kPi;  // half-way to the lower limit: h / 4
  EXPECT_NEAR(centringCost(q, w, lo, hi), 0.5 * kPi, 1e-12);
  JointVector off = w;
  off[3] = 0.0;  // a zero-weight joint is free
  EXPECT_DOUBLE_EQ(centringCost(q, off, lo, hi), 0.0);
  // Asymmetric range [0, 2]: centre 1, half-width 1.
  JointVector a = JointVector::Zero(), b = JointVector::Constant(2.0);
  EXPECT_NEAR(centringCost(JointVector::Constant(1.0), w, a, b), 0.0, 1e-12);
  EXPECT_NEAR(centringCost(JointVector::Zero(), w, a, b), 6.0, 1e-12);
  MotionOptions m;
  m.centring = -0.1;
  EXPECT_THROW(validate(m), ParameterError);
}

// The pipe scanned all round (Eq. (3) leaf, d = 6 mm) at the README's base: with least motion alone and
// no limit, joint 4 winds up to its +2 pi limit and unwinds by a full turn; with the default centring
// and motion limit it does not.
TEST(JointCentring, ThePipeIsScannedWithoutUnwinds) {
  SimulatedScanOptions o;
  o.step = 6.0;
  o.kappa = 1.0 / 60.0;
  o.evaluate = false;
  o.robot.model = "ur10e";
  o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(-700.0, 0.0, -200.0));
  const TriangleMesh pipe = meshes::makePiece("pipe_with_hole");
  const SimulatedScan defaults = simulateScan(pipe, o);
  EXPECT_EQ(defaults.robot->unwinds, 0u);
  EXPECT_TRUE(defaults.robot->unreachable.empty());
  o.robot.motion.centring = 0.0;
  o.robot.motionLimit = 0.0;
  const SimulatedScan plain = simulateScan(pipe, o);
  EXPECT_GT(plain.robot->unwinds, 0u);
  // Where the wind-up happens: a joint at (within a step of) its limit before the full turn.
  const JointVector hi = ur10eOptions(o.robot).upper, lo = ur10eOptions(o.robot).lower;
  bool atLimit = false;
  for (std::size_t i = 1; i < plain.robot->moves.size(); ++i) {
    const JointVector& a = plain.robot->moves[i - 1].q;
    if ((plain.robot->moves[i].q - a).cwiseAbs().maxCoeff() > kPi)
      atLimit = atLimit || ((hi - a).minCoeff() < 0.5 || (a - lo).minCoeff() < 0.5);
  }
  EXPECT_TRUE(atLimit);
}

TEST(MotionLimitDefault, ResolvedFromTheStepUnlessGivenOrSwitchedOff) {
  RobotSetup setup;
  setup.model = "ur10e";
  setup.base = Eigen::Isometry3d::Identity();
  const double d3 = motionOptions(setup, 3.0, 0.0, 30.0).motionLimit;
  EXPECT_DOUBLE_EQ(d3, defaultMotionLimit(3.0, 0.0, 30.0, setup.toolOffset));
  EXPECT_NEAR(motionOptions(setup, 6.0, 0.0, 30.0).motionLimit, 2.0 * d3, 1e-15);  // linear in d
  // Without a curvature (--online, --leaf) there is no default.
  EXPECT_TRUE(std::isinf(motionOptions(setup, 3.0, std::nullopt, 30.0).motionLimit));
  // Curvature adds the turn of the normal: more motion per step on a curved part.
  EXPECT_GT(motionOptions(setup, 3.0, 1.0 / 60.0, 30.0).motionLimit, 3.0 * d3);
  setup.motionLimit = 0.05;
  EXPECT_DOUBLE_EQ(motionOptions(setup, 3.0, std::nullopt, 30.0).motionLimit, 0.05);
  setup.motionLimit = 0.0;  // none
  EXPECT_TRUE(std::isinf(motionOptions(setup, 3.0, std::nullopt, 30.0).motionLimit));
  setup.motionLimit = -1.0;
  EXPECT_THROW(validate(setup), ParameterError);
  RobotSetup none;
  none.motionLimit = 0.1;  // without a robot
  EXPECT_THROW(validate(none), ParameterError);
}

// The default lets every ordinary step through: on a flat plate at the README's base, no move between
// targets at most a diagonal step apart (sqrt(2) d) needs more joint motion than the default limit.
TEST(MotionLimitDefault, LetsEveryStepBetweenNeighboursThroughOnAPlate) {
  SimulatedScanOptions o;
  o.step = 6.0;
  o.kappa = 0.0;
  o.evaluate = false;
  o.robot.model = "ur10e";
  o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(-650.0, 0.0, -300.0));
  o.robot.motionLimit = 0.0;
  const SimulatedScan out = simulateScan(meshes::flatPlate(200, 200, 5), o);
  const double limit = defaultMotionLimit(o.step, 0.0, o.sensor.beams.standoff, o.robot.toolOffset);
  std::size_t neighbours = 0;
  for (std::size_t i = 2; i < out.robot->moves.size(); ++i) {
    const RobotMove& m = out.robot->moves[i];
    const RobotMove& prev = out.robot->moves[i - 1];
    const double apart = (out.scan.probe(static_cast<std::size_t>(m.probe)).pose.origin -
                          out.scan.probe(static_cast<std::size_t>(prev.probe)).pose.origin)
                             .norm();
    if (apart > std::sqrt(2.0) * o.step * 1.001) continue;
    ++neighbours;
    EXPECT_LE(m.cost, limit) << i;
  }
  EXPECT_GT(neighbours, out.robot->moves.size() / 2);
}

}  // namespace
}  // namespace csfa
