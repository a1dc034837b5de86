// Targets the arm cannot measure without touching what it has discovered (--avoid-collisions): a target
// whose every IK branch is inside the grown points is skipped (a no-data probe for the planner) and
// never moved to; one that is clear a few millimetres farther out is measured from there; on a part
// where the wrist does not fit, no measuring pose of the avoiding scan touches the true mesh, and the
// same seed gives the same joint path byte for byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <span>
#include <sstream>

#include "csfa/io/robot_files.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/robot/collision_model.h"
#include "csfa/robot/motion_policy.h"
#include "csfa/robot/robot_setup.h"
#include "csfa/robot/transit_planner.h"
#include "csfa/scan/simulated_scan.h"
#include "support/brute_clearance.h"
#include "support/list_planner.h"
#include "support/small_bowl_scan.h"

namespace csfa {
namespace {

constexpr double kStandoff = 30.0;

using testing::ListPlanner;

// A configuration with the tool pointing down at a comfortable reach, turned about the base by q1.
JointVector down(double q1) {
  return (JointVector() << q1, -1.2, 1.6, -1.97, -1.5707963267948966, 0.0).finished();
}

// The target whose measuring pose at kStandoff is the tool pose of q.
Hypothesis targetAt(const Ur10e& arm, const JointVector& q) {
  const Eigen::Isometry3d t = arm.toolPose(q);
  const Eigen::Vector3d axis = t.linear().col(2);
  return {t.translation() + kStandoff * axis, -axis, -1};
}

struct Rig {
  ArmGeometry geometry;
  std::vector<Eigen::Vector3d> discovered;
  SimulatedUr10e arm{Ur10eOptions{}, down(0.6)};
  MotionOptions motion;
  AvoidanceOptions avoid;
  Aabb workspace{Eigen::Vector3d(-300, -300, -100), Eigen::Vector3d(300, 300, 100)};
};

// The smallest distance ahead of the TCP, in 0.25 mm steps below `limit`, at which a point on the tool
// axis is clear of the arm at q (grown by the avoidance margin); `limit` when none is.
double clearAhead(const Rig& rig, const JointVector& q, double limit) {
  const Ur10e& k = rig.arm.kinematics();
  const Eigen::Isometry3d tcp = k.toolPose(q);
  double ahead = 0.0;
  for (; ahead < limit; ahead += 0.25) {
    PointObstacle probe(rig.avoid.margin);
    const std::vector<Eigen::Vector3d> one{tcp.translation() + ahead * tcp.linear().col(2)};
    probe.add(one);
    if (probe.clearance(k, q, rig.geometry) >= rig.geometry.contactTolerance) break;
  }
  return ahead;
}

TEST(BlockedTarget, EveryBranchInsideTheDiscoveredPointsIsSkippedAndNotExecuted) {
  for (const bool measure : {false, true}) {
    Rig rig;
    rig.avoid.measureBlocked = measure;
    const Ur10e& k = rig.arm.kinematics();
    // A discovered point at the blocked target's TCP: every IK branch of that pose, at any stand-off
    // within +-4 mm, has the sensor head on it.
    const Hypothesis blocked = targetAt(k, down(0.0)), clear = targetAt(k, down(0.3));
    rig.discovered.push_back(k.toolPose(down(0.0)).translation());
    AvoidingRobot avoid(rig.arm, {rig.geometry, rig.avoid}, rig.motion,
                        [&]() -> const std::vector<Eigen::Vector3d>& { return rig.discovered; });
    MotionPolicy policy(avoid, rig.motion, rig.workspace, kStandoff);
    ASSERT_TRUE(policy.start(poseFor(targetAt(k, down(0.6)), kStandoff)));
    ListPlanner planner({blocked, clear});
    const std::optional<MotionPolicy::Pick> pick = policy.next(planner);
    ASSERT_TRUE(pick);
    RobotScanReport report = policy.finish();
    avoid.finish(report);
    ASSERT_TRUE(report.avoidance);
    // The arm is never at the blocked pose: no executed configuration has its TCP within 10 mm of it.
    const auto visits = [&](const Eigen::Vector3d& tcp) {
      for (const RobotMove& m : report.moves)
        if ((k.toolPose(m.q).translation() - tcp).norm() < 10.0) return true;
      return false;
    };
    if (measure) {
      // Measured as decided: the collision at the measuring pose is left in.
      EXPECT_EQ((pick->target.point - blocked.point).norm(), 0.0);
      EXPECT_TRUE(visits(rig.discovered[0]));
      EXPECT_EQ(report.avoidance->blockedTargets, 1u);
      EXPECT_EQ(report.avoidance->skippedTargets, 0u);
      EXPECT_TRUE(planner.reported.empty());
      continue;
    }
    EXPECT_EQ((pick->target.point - clear.point).norm(), 0.0);
    EXPECT_FALSE(visits(rig.discovered[0]));
    ASSERT_EQ(planner.reported.size(), 1u);  // the skipped one: a probe with no data
    EXPECT_EQ((planner.reported[0].target - blocked.point).norm(), 0.0);
    EXPECT_FALSE(planner.reported[0].data);
    ASSERT_EQ(report.refused.size(), 1u);
    EXPECT_EQ(report.avoidance->skippedTargets, 1u);
    EXPECT_EQ(report.avoidance->blockedTargets, 0u);
    EXPECT_EQ(report.reachable, 1u);
    EXPECT_TRUE(report.unreachable.empty());
    PointObstacle obstacle(rig.avoid.margin);
    obstacle.add(rig.discovered);
    for (const RobotMove& m : report.moves)
      EXPECT_GE(obstacle.clearance(k, m.q, rig.geometry), rig.geometry.contactTolerance);
  }
}

// An arm that answers the pose at the nominal stand-off only with wrist 1 turned a full turn (the same
// tool pose, a joint move of 2 pi) and, when `everywhere`, every other pose too.
class FullTurnAtTheStandoff : public SimulatedUr10e {
 public:
  FullTurnAtTheStandoff(const Hypothesis& target, bool everywhere)
      : SimulatedUr10e(Ur10eOptions{}, down(0.0)), target_(target), everywhere_(everywhere) {}
  std::optional<JointVector> admit(const JointVector& q) override {
    const double range = (kinematics().toolPose(q).translation() - target_.point).norm();
    if (!everywhere_ && std::abs(range - kStandoff) > 1e-6) return q;
    JointVector turned = q;
    turned[3] += turned[3] < 0.0 ? 2.0 * std::numbers::pi : -2.0 * std::numbers::pi;
    return turned;
  }

 private:
  Hypothesis target_;
  bool everywhere_;
};

TEST(BlockedTarget, AnotherBranchThatUnwindsGivesWayToAShiftedPoseAndIsTakenWhenNothingElseIs) {
  for (const bool everywhere : {false, true}) {
    const Ur10e k{Ur10eOptions{}};
    const Hypothesis h = targetAt(k, down(0.05));
    FullTurnAtTheStandoff arm(h, everywhere);
    MotionOptions motion;
    const Aabb workspace{Eigen::Vector3d(-2000, -2000, -2000), Eigen::Vector3d(2000, 2000, 2000)};
    MotionPolicy policy(arm, motion, workspace, kStandoff);
    ListPlanner planner({h});
    const std::optional<MotionPolicy::Pick> pick = policy.next(planner);
    ASSERT_TRUE(pick);
    const RobotScanReport report = policy.finish();
    ASSERT_EQ(report.moves.size(), 1u);
    const double range = (pick->pose.origin - h.point).norm();
    if (!everywhere) {
      // Measured 4 mm farther out on the branch the arm is on: no joint turns by more than pi.
      EXPECT_NEAR(range, kStandoff + motion.standoffShift, 1e-9);
      EXPECT_EQ(report.shiftedStandoffs, 1u);
      EXPECT_EQ(report.otherConfigurations, 0u);
      EXPECT_EQ(report.unwinds, 0u);
      EXPECT_LT((report.moves[0].q - down(0.0)).cwiseAbs().maxCoeff(), std::numbers::pi);
      continue;
    }
    // Every pose needs the full turn: the target is still measured, at the stand-off, with it.
    EXPECT_NEAR(range, kStandoff, 1e-9);
    EXPECT_EQ(report.shiftedStandoffs, 0u);
    EXPECT_EQ(report.tiltedPoses, 0u);
    EXPECT_EQ(report.otherConfigurations, 1u);
    EXPECT_EQ(report.unwinds, 1u);
    EXPECT_TRUE(planner.reported.empty());
  }
}

TEST(BlockedTarget, ClearFartherOutIsMeasuredFromTheShiftedStandoff) {
  Rig rig;
  const Ur10e& k = rig.arm.kinematics();
  const JointVector q = down(0.0);
  const Eigen::Isometry3d tcp = k.toolPose(q);
  const Eigen::Vector3d axis = tcp.linear().col(2);
  // A point on the tool axis ahead of the TCP, placed where the pose just touches it (the smallest
  // distance ahead at which the grown point is clear, less 1 mm): 4 mm farther out it is clear.
  const double ahead = clearAhead(rig, q, 60.0);
  ASSERT_GT(ahead, 1.0);
  ASSERT_LT(ahead, 60.0);
  rig.discovered.push_back(tcp.translation() + (ahead - 1.0) * axis);
  AvoidingRobot avoid(rig.arm, {rig.geometry, rig.avoid}, rig.motion,
                      [&]() -> const std::vector<Eigen::Vector3d>& { return rig.discovered; });
  MotionPolicy policy(avoid, rig.motion, rig.workspace, kStandoff);
  ASSERT_TRUE(policy.start(poseFor(targetAt(k, down(0.6)), kStandoff)));
  const Hypothesis h = targetAt(k, q);
  ListPlanner planner({h});
  const std::optional<MotionPolicy::Pick> pick = policy.next(planner);
  ASSERT_TRUE(pick);
  // The pose the robot takes, and so the one the sensor measures from: the stand-off + 4 mm.
  EXPECT_NEAR((pick->pose.origin - (h.point + (kStandoff + rig.motion.standoffShift) * h.normal)).norm(), 0.0,
              1e-9);
  EXPECT_NEAR((k.toolPose(avoid.configuration()).translation() - pick->pose.origin).norm(), 0.0, 1e-6);
  RobotScanReport report = policy.finish();
  avoid.finish(report);
  EXPECT_EQ(report.avoidance->shiftedStandoffs, 1u);
  EXPECT_EQ(report.avoidance->skippedTargets, 0u);
  EXPECT_EQ(report.targets.back().origin, pick->pose.origin);
  // Without the shift, the tilted axis (through the target, 20 deg off the normal) is taken.
  {
    Rig tilt;
    tilt.motion.standoffShift = 0.0;
    tilt.discovered = rig.discovered;
    AvoidingRobot arm(tilt.arm, {tilt.geometry, tilt.avoid}, tilt.motion,
                      [&]() -> const std::vector<Eigen::Vector3d>& { return tilt.discovered; });
    MotionPolicy p(arm, tilt.motion, tilt.workspace, kStandoff);
    ASSERT_TRUE(p.start(poseFor(targetAt(k, down(0.6)), kStandoff)));
    ListPlanner l({h});
    const std::optional<MotionPolicy::Pick> t = p.next(l);
    ASSERT_TRUE(t);
    EXPECT_NEAR(std::acos(std::clamp(t->pose.axis.dot(-h.normal), -1.0, 1.0)) * 180.0 / 3.141592653589793,
                tilt.motion.refusedTilt, 1e-9);
    EXPECT_NEAR((t->pose.origin + kStandoff * t->pose.axis - h.point).norm(), 0.0, 1e-9);  // through it
    EXPECT_EQ(p.finish().tiltedPoses, 1u);
  }
  // Without the shift or the tilt the same target is skipped.
  Rig off;
  off.motion.standoffShift = 0.0;
  off.motion.refusedTilt = 0.0;
  off.discovered = rig.discovered;
  AvoidingRobot avoid2(off.arm, {off.geometry, off.avoid}, off.motion,
                       [&]() -> const std::vector<Eigen::Vector3d>& { return off.discovered; });
  MotionPolicy policy2(avoid2, off.motion, off.workspace, kStandoff);
  ASSERT_TRUE(policy2.start(poseFor(targetAt(k, down(0.6)), kStandoff)));
  ListPlanner planner2({h});
  EXPECT_FALSE(policy2.next(planner2));
  EXPECT_EQ(policy2.finish().refused.size(), 1u);
}

// A discovered point on the target's normal, between the target and the sensor: a tilt by theta about
// the target keeps it a cos(theta) along the new axis from the target, so it is clear of the head when
// the stand-off less that exceeds the distance ahead of the TCP at which a point on the axis is clear.
// Placed where it blocks the 20 deg tilts but not 40 deg ones, the default second ring (2 x 20 deg)
// measures the target; with one ring it is skipped.
TEST(BlockedTarget, TheSecondTiltRingMeasuresWhatTheFirstDoesNot) {
  const double ringsDeg[] = {20.0, 40.0};
  Rig probe;
  const Ur10e& k = probe.arm.kinematics();
  const JointVector q = down(0.0);
  const double ahead = clearAhead(probe, q, 30.0);
  ASSERT_GT(ahead, 1.0);
  ASSERT_LT(ahead, 29.0);
  const Hypothesis h = targetAt(k, q);
  const double a = (kStandoff - ahead) / std::cos(30.0 * 3.141592653589793 / 180.0);  // between the rings
  for (const std::size_t rings : {std::size_t{1}, MotionOptions{}.tiltRings}) {
    Rig rig;
    ASSERT_EQ(rig.motion.refusedTilt, ringsDeg[0]);
    rig.motion.standoffShift = 0.0;
    rig.motion.tiltRings = rings;
    rig.discovered.push_back(h.point + a * h.normal);
    AvoidingRobot avoid(rig.arm, {rig.geometry, rig.avoid}, rig.motion,
                        [&]() -> const std::vector<Eigen::Vector3d>& { return rig.discovered; });
    MotionPolicy policy(avoid, rig.motion, rig.workspace, kStandoff);
    ASSERT_TRUE(policy.start(poseFor(targetAt(k, down(0.6)), kStandoff)));
    ListPlanner planner({h});
    const std::optional<MotionPolicy::Pick> pick = policy.next(planner);
    const RobotScanReport report = policy.finish();
    if (rings == 1) {
      EXPECT_FALSE(pick);
      EXPECT_EQ(report.refused.size(), 1u);
      continue;
    }
    ASSERT_EQ(rings, 2u);  // the default
    ASSERT_TRUE(pick);
    EXPECT_NEAR(std::acos(std::clamp(pick->pose.axis.dot(-h.normal), -1.0, 1.0)) * 180.0 / 3.141592653589793,
                ringsDeg[1], 1e-9);
    EXPECT_NEAR((pick->pose.origin + kStandoff * pick->pose.axis - h.point).norm(), 0.0, 1e-9);  // through it
    EXPECT_EQ(report.tiltedPoses, 1u);
    EXPECT_TRUE(report.refused.empty());
  }
}

// An arm that admits only poses whose tool axis lies within 5 deg of `axis`: the surface's true normal
// is -axis, and the wrist fits nowhere else.
class OnlyAlong : public SimulatedUr10e {
 public:
  explicit OnlyAlong(const Eigen::Vector3d& axis) : SimulatedUr10e(Ur10eOptions{}, down(0.6)), axis_(axis) {}
  std::optional<JointVector> admit(const JointVector& q) override {
    if (kinematics().toolPose(q).linear().col(2).dot(axis_) >= std::cos(5.0 * std::numbers::pi / 180.0))
      return q;
    return std::nullopt;
  }

 private:
  Eigen::Vector3d axis_;
};

// A target whose hypothesised normal is 60 deg off the surface's: no pose of the ladder round it is
// admitted, so it is skipped (a no-data probe). Once the open list is empty it is revisited with the
// mean normal of the surface discovered round it, and measured from straight above that surface. Not
// with --revisit-tilt 0, not when the surface round it has been reached since, and only once.
TEST(BlockedTarget, ASkippedTargetIsRevisitedWithTheNormalOfTheSurfaceRoundIt) {
  const double step = 3.0;
  const Ur10e k{Ur10eOptions{}};
  const Hypothesis truth = targetAt(k, down(0.0));  // its normal is the surface's
  const Eigen::Vector3d side = truth.normal.unitOrthogonal();
  const double off = 60.0 * std::numbers::pi / 180.0;
  Hypothesis h = truth;
  h.normal = std::cos(off) * truth.normal + std::sin(off) * side;
  const Aabb workspace{Eigen::Vector3d(-2000, -2000, -2000), Eigen::Vector3d(2000, 2000, 2000)};
  enum class Case { Revisit, Off, Reached, Refused };
  for (const Case c : {Case::Revisit, Case::Off, Case::Reached, Case::Refused}) {
    OnlyAlong arm(c == Case::Refused ? Eigen::Vector3d(-side) : Eigen::Vector3d(-truth.normal));
    MotionOptions motion;
    if (c == Case::Off) motion.revisitTilt = 0.0;
    MotionPolicy policy(arm, motion, workspace, kStandoff, step);
    ListPlanner planner({h});
    // The surface found round the target: four points 1.5 steps out, with the true normal.
    for (int i = 0; i < 4; ++i) {
      const double b = 0.5 * std::numbers::pi * i;
      const Eigen::Vector3d t = std::cos(b) * side + std::sin(b) * truth.normal.cross(side);
      planner.discover(truth.point + 1.5 * step * t, truth.normal);
    }
    if (c == Case::Reached) planner.discover(truth.point + 0.4 * step * side, truth.normal);
    const std::optional<MotionPolicy::Pick> pick = policy.next(planner);
    const RobotScanReport report = policy.finish();
    ASSERT_EQ(planner.reported.size(), 1u);  // the skip
    EXPECT_FALSE(planner.reported[0].data);
    EXPECT_EQ(report.refused.size(), 1u);
    if (c != Case::Revisit) {
      EXPECT_FALSE(pick);
      EXPECT_EQ(report.revisits, c == Case::Refused ? 1u : 0u);
      continue;
    }
    ASSERT_TRUE(pick);
    EXPECT_EQ(report.revisits, 1u);
    EXPECT_FALSE(pick->fallback);  // a revisit is not kept again
    EXPECT_NEAR((pick->pose.axis + truth.normal).norm(), 0.0, 1e-9);
    EXPECT_NEAR((pick->pose.origin + kStandoff * pick->pose.axis - truth.point).norm(), 0.0, 1e-9);
    EXPECT_EQ(report.reachable, 1u);
  }
}

// A sheet measured from both sides: round the skipped target three discovered points face away from the
// side the arm can measure from (the far side) and one faces towards it. The mean of all four points
// away, where the wrist does not fit; the revisit tries the larger group's normal first, then the
// other's, and measures the target straight along the near side's normal. With no near-side point it
// has no pose to try and gives the target up.
TEST(BlockedTarget, ARevisitOnASheetTriesTheOtherSidesNormalWhenItsOwnSideIsRefused) {
  const double step = 3.0;
  const Ur10e k{Ur10eOptions{}};
  const Hypothesis truth = targetAt(k, down(0.0));  // its normal is the near side's
  const Eigen::Vector3d side = truth.normal.unitOrthogonal(), across = truth.normal.cross(side);
  const double off = 60.0 * std::numbers::pi / 180.0;
  Hypothesis h = truth;
  h.normal = std::cos(off) * truth.normal + std::sin(off) * side;
  const Aabb workspace{Eigen::Vector3d(-2000, -2000, -2000), Eigen::Vector3d(2000, 2000, 2000)};
  for (const bool nearSide : {true, false}) {
    OnlyAlong arm(-truth.normal);
    MotionOptions motion;
    MotionPolicy policy(arm, motion, workspace, kStandoff, step);
    ListPlanner planner({h});
    for (int i = 0; i < 3; ++i) {
      const double b = 2.0 * std::numbers::pi * i / 3.0;
      planner.discover(truth.point + 1.5 * step * (std::cos(b) * side + std::sin(b) * across), -truth.normal);
    }
    if (nearSide) planner.discover(truth.point - 1.5 * step * across, truth.normal);
    const std::optional<MotionPolicy::Pick> pick = policy.next(planner);
    const RobotScanReport report = policy.finish();
    ASSERT_EQ(planner.reported.size(), 1u);  // the skip
    EXPECT_EQ(report.revisits, 1u);
    if (!nearSide) {
      EXPECT_FALSE(pick);
      continue;
    }
    ASSERT_TRUE(pick);
    EXPECT_NEAR((pick->pose.axis + truth.normal).norm(), 0.0, 1e-9);
    EXPECT_NEAR((pick->pose.origin + kStandoff * pick->pose.axis - truth.point).norm(), 0.0, 1e-9);
  }
}

std::string jointsCsv(const RobotScanReport& report, const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(::testing::TempDir()) / name;
  writeJointsCsv(p, report);
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

using testing::bruteClearance;

struct MeasuringPoses {
  std::size_t insideDiscovered = 0;  // inside the points discovered before the probe, grown by the margin
  std::size_t touchingMesh = 0;      // in contact with the true mesh
};

MeasuringPoses measuringPoses(const TriangleMesh& mesh, const SimulatedScan& out, const RobotSetup& setup) {
  const ArmObstacle truth = ArmObstacle::fromMesh(mesh);
  const Ur10e arm(ur10eOptions(setup));
  const ScanResult& scan = out.scan;
  // Points discovered before probe p: one past the largest point index of the Surface probes before it.
  std::vector<std::size_t> before(scan.probeCount() + 1, 0);
  for (std::size_t p = 0; p < scan.probeCount(); ++p) {
    const CompactProbe c = scan.probeList.at(p);
    before[p + 1] =
        (c.flags & CompactProbe::kSurface) ? std::max<std::size_t>(before[p], c.point + 1) : before[p];
  }
  MeasuringPoses n;
  for (const RobotMove& m : out.robot->moves) {
    if (m.probe < 0) continue;
    const std::span<const Eigen::Vector3d> known(scan.points.data(),
                                                 before[static_cast<std::size_t>(m.probe)]);
    if (bruteClearance(arm, m.q, setup.geometry, known, setup.avoidance.margin) <= 0.0) ++n.insideDiscovered;
    if (truth.clearance(arm, m.q, setup.geometry) < setup.geometry.contactTolerance) ++n.touchingMesh;
  }
  return n;
}

TEST(BlockedTarget, AvoidingBowlScanNeverMeasuresInsideWhatItHasSeenAndRepeats) {
  // A small bowl scanned from inside: near its wall the wrist does not fit.
  const TriangleMesh mesh = meshes::bowl(80.0);
  const SimulatedScanOptions o = testing::smallBowlAvoidingScan();
  SimulatedScanOptions measured = o;
  measured.robot.avoidance.measureBlocked = true;
  const SimulatedScan skip = simulateScan(mesh, o), keep = simulateScan(mesh, measured);
  ASSERT_TRUE(skip.robot && skip.robot->avoidance && keep.robot && keep.robot->avoidance);
  const MeasuringPoses skipped = measuringPoses(mesh, skip, o.robot);
  const MeasuringPoses kept = measuringPoses(mesh, keep, measured.robot);
  // The case this is about: measuring every target puts the arm inside the discovered surface (and
  // against the true bowl) at some measuring poses.
  EXPECT_GT(keep.robot->avoidance->blockedTargets, 0u);
  EXPECT_GT(kept.insideDiscovered, 0u);
  EXPECT_GT(kept.touchingMesh, 0u);
  // Skipping: no measuring pose inside what had been discovered (by the brute force), those targets
  // consumed as probes with no data, and fewer measuring poses against the true bowl. The ones left
  // touch surface not yet discovered when the pose was taken.
  EXPECT_GT(skip.robot->avoidance->skippedTargets, 0u);
  EXPECT_EQ(skip.robot->refused.size(), skip.robot->avoidance->skippedTargets);
  EXPECT_EQ(skip.robot->avoidance->blockedTargets, 0u);
  EXPECT_EQ(skipped.insideDiscovered, 0u);
  EXPECT_LT(skipped.touchingMesh, kept.touchingMesh);
  // Same seed, same joints.csv.
  const SimulatedScan again = simulateScan(mesh, o);
  EXPECT_EQ(jointsCsv(*skip.robot, "blocked_a.csv"), jointsCsv(*again.robot, "blocked_b.csv"));
}

}  // namespace
}  // namespace csfa
