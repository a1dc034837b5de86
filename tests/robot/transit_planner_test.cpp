// Avoidance against the discovered points: the grown-point clearance against a brute force, an OMPL
// transit around a discovered panel that is collision-free by dense brute-force sampling and identical
// for the same seed, and the avoiding robot planning a transit direct, falling back to the safe point
// only when no plan exists.
#include "csfa/robot/transit_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"
#include "support/brute_clearance.h"

namespace csfa {
namespace {

// A horizontal square grid of points centred at `centre` (side `side`, spacing `h`): a discovered panel.
std::vector<Eigen::Vector3d> panelPoints(const Eigen::Vector3d& centre, double side, double h) {
  std::vector<Eigen::Vector3d> pts;
  const int n = static_cast<int>(std::ceil(side / h));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      pts.push_back(centre + Eigen::Vector3d(-0.5 * side + i * side / n, -0.5 * side + j * side / n, 0));
  return pts;
}

using testing::bruteClearance;

constexpr double kD1 = 180.7;
const Eigen::Vector3d kPanelCentre(-800, 0, kD1);

JointVector sweepEnd(double q1) {
  JointVector q = JointVector::Zero();
  q[0] = q1;
  return q;
}

TEST(PointObstacle, ClearanceMatchesBruteForceWithinTenPercent) {
  const Ur10e arm;
  const ArmGeometry g;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(-700 + 400 * u(rng), 300 * u(rng), 100 + 150 * u(rng));
  PointObstacle obstacle(10.0);
  // Added in three pieces: the first two go into the tree, the last 50 (under 1/32 of the 2950 in it)
  // stay outside it and are searched one by one, so both count.
  const std::span<const Eigen::Vector3d> all(pts);
  obstacle.add(all.subspan(0, 100));
  obstacle.add(all.subspan(100, 2850));
  obstacle.add(all.subspan(2950));
  EXPECT_EQ(obstacle.size(), pts.size());
  // Fewer points than the tree is built for: all searched one by one (culled by the body's box), so the
  // clearance is the brute force's exactly.
  const std::vector<Eigen::Vector3d> few(pts.begin(), pts.begin() + 30);
  PointObstacle small(10.0);
  small.add(few);
  int positive = 0, fewPositive = 0;
  for (int trial = 0; trial < 30; ++trial) {
    JointVector q;
    for (int j = 0; j < 6; ++j) q[j] = 3.0 * u(rng);
    const double brute = bruteClearance(arm, q, g, pts, 10.0);
    const double fast = obstacle.clearance(arm, q, g);
    EXPECT_GE(fast, brute - 1e-9) << trial;
    EXPECT_LE(fast, 1.1 * brute + 1e-9) << trial;
    positive += brute > 0.0;
    const double fewBrute = bruteClearance(arm, q, g, few, 10.0);
    EXPECT_NEAR(small.clearance(arm, q, g), fewBrute, 1e-9) << trial;
    fewPositive += fewBrute > 0.0;
  }
  EXPECT_GT(positive, 5);
  EXPECT_GT(fewPositive, 5);
  EXPECT_TRUE(std::isinf(PointObstacle(5.0).clearance(arm, JointVector::Zero(), g)));
}

TEST(TransitPlanner, PlansAroundTheDiscoveredPanelCollisionFreeAndRepeatably) {
  const Ur10e arm;
  const ArmGeometry g;
  const std::vector<Eigen::Vector3d> pts = panelPoints(kPanelCentre, 120.0, 10.0);
  const double margin = 10.0;
  PointObstacle obstacle(margin);
  obstacle.add(pts);
  const JointVector from = sweepEnd(-0.8), to = sweepEnd(0.8);
  ASSERT_TRUE(obstacle.checkMove(arm, from, to, g).contact);  // the straight sweep goes through it
  AvoidanceOptions o;
  const TransitPlan plan = planTransit(arm, from, to, obstacle, g, o, 7);
  ASSERT_TRUE(plan.planned);
  ASSERT_GE(plan.path.size(), 3u);
  EXPECT_EQ(plan.path.front(), from);
  EXPECT_EQ(plan.path.back(), to);
  EXPECT_LE(plan.path.size(), plan.rawWaypoints);  // shortened, never lengthened
  // Dense uniform sampling of every leg against the brute-force clearance of the grown points.
  for (std::size_t i = 0; i + 1 < plan.path.size(); ++i)
    for (int k = 0; k <= 100; ++k) {
      const JointVector q = plan.path[i] + (k / 100.0) * (plan.path[i + 1] - plan.path[i]);
      ASSERT_GT(bruteClearance(arm, q, g, pts, margin), 0.0) << "leg " << i << " sample " << k;
    }
  // The same seed, the same joint path (bit for bit); planning again does not depend on the first.
  const TransitPlan again = planTransit(arm, from, to, obstacle, g, o, 7);
  ASSERT_EQ(again.path.size(), plan.path.size());
  for (std::size_t i = 0; i < plan.path.size(); ++i) EXPECT_EQ(again.path[i], plan.path[i]) << i;
  EXPECT_TRUE(planTransit(arm, from, to, obstacle, g, o, 8).planned);
}

TEST(TransitPlanner, ClearLineIsKeptAndBlockedEndsAreNotPlanned) {
  const Ur10e arm;
  const ArmGeometry g;
  PointObstacle obstacle(10.0);
  obstacle.add(panelPoints(kPanelCentre, 120.0, 10.0));
  JointVector a = sweepEnd(-0.8), b = sweepEnd(0.8);
  a[1] = b[1] = -0.6;  // the arm raised: the sweep passes above the panel
  const TransitPlan straight = planTransit(arm, a, b, obstacle, g, {}, 1);
  ASSERT_TRUE(straight.planned);
  EXPECT_EQ(straight.path.size(), 2u);
  // An end inside the grown points: nothing to plan.
  const TransitPlan none = planTransit(arm, sweepEnd(-0.8), sweepEnd(0.0), obstacle, g, {}, 1);
  EXPECT_FALSE(none.planned);
  EXPECT_TRUE(none.path.empty());
}

TEST(AvoidingRobot, TransitGoesDirectWhenPlannedAndThroughTheSafePointOtherwise) {
  const ArmGeometry g;
  const std::vector<Eigen::Vector3d> pts = panelPoints(kPanelCentre, 120.0, 10.0);
  MotionOptions motion;
  const JointVector safe = (JointVector() << 0.0, -1.2, 0.8, -1.2, -1.57, 0.0).finished();
  {
    SimulatedUr10e arm(Ur10eOptions{}, sweepEnd(-0.8));
    AvoidingRobot avoid(arm, {g, {}}, motion, [&]() -> const std::vector<Eigen::Vector3d>& { return pts; });
    avoid.execute({sweepEnd(-0.8), MoveKind::Start, 0.0, 0.0, -1});
    avoid.execute({safe, MoveKind::SafePoint, 0.0, 0.0, -1});
    EXPECT_EQ(avoid.configuration(), sweepEnd(-0.8));  // the safe point is held back
    avoid.execute({sweepEnd(0.8), MoveKind::Transit, 0.0, 0.0, 0});
    EXPECT_EQ(arm.configuration(), sweepEnd(0.8));
    RobotScanReport report;
    avoid.finish(report);
    ASSERT_TRUE(report.avoidance);
    EXPECT_EQ(report.avoidance->plannedTransits, 1u);
    EXPECT_EQ(report.avoidance->viaSafePoint, 0u);
    EXPECT_GE(report.avoidance->waypoints, 1u);
    ASSERT_EQ(report.moves.size(), 2u + report.avoidance->waypoints);
    for (const RobotMove& m : report.moves) EXPECT_NE(m.kind, MoveKind::SafePoint);
    EXPECT_EQ(report.moves.back().probe, 0);
    // Every executed move is clear of the grown points.
    PointObstacle obstacle(AvoidanceOptions{}.margin);
    obstacle.add(pts);
    for (std::size_t i = 1; i < report.moves.size(); ++i)
      EXPECT_FALSE(obstacle.checkMove(arm.kinematics(), report.moves[i - 1].q, report.moves[i].q, g).contact);
    EXPECT_GT(report.motionSeconds, 0.0);
  }
  {
    // A discovered point at the target's TCP: every IK branch of that pose has the head on it, so
    // planning fails and the transit keeps the safe point.
    SimulatedUr10e arm(Ur10eOptions{}, sweepEnd(-0.8));
    std::vector<Eigen::Vector3d> blocked = pts;
    blocked.push_back(arm.kinematics().toolPose(sweepEnd(0.0)).translation());
    AvoidingRobot avoid(arm, {g, {}}, motion,
                        [&]() -> const std::vector<Eigen::Vector3d>& { return blocked; });
    avoid.execute({sweepEnd(-0.8), MoveKind::Start, 0.0, 0.0, -1});
    avoid.execute({safe, MoveKind::SafePoint, 0.0, 0.0, -1});
    avoid.execute({sweepEnd(0.0), MoveKind::Transit, 0.0, 0.0, 0});
    RobotScanReport report;
    avoid.finish(report);
    EXPECT_EQ(report.avoidance->viaSafePoint, 1u);
    EXPECT_EQ(report.avoidance->blockedTargets, 1u);
    ASSERT_EQ(report.moves.size(), 3u);
    EXPECT_EQ(report.moves[1].kind, MoveKind::SafePoint);
    EXPECT_EQ(report.moves[1].q, safe);
  }
}

// The unwinds reported with avoidance are those of the moves executed: a safe point the policy moved to
// (a 3.5 rad turn of joint 4 away) that the planned transit leaves out is no unwind; taken when
// planning fails, it is one.
TEST(AvoidingRobot, UnwindsAreCountedOnTheExecutedMoves) {
  const ArmGeometry g;
  const std::vector<Eigen::Vector3d> pts = panelPoints(kPanelCentre, 120.0, 10.0);
  const MotionOptions motion;
  JointVector safe = sweepEnd(0.0);
  safe[1] = -1.2;
  safe[3] = 3.5;
  for (const bool blocked : {false, true}) {
    SimulatedUr10e arm(Ur10eOptions{}, sweepEnd(-0.8));
    std::vector<Eigen::Vector3d> seen = pts;
    if (blocked) seen.push_back(arm.kinematics().toolPose(sweepEnd(0.0)).translation());
    AvoidingRobot avoid(arm, {g, {}}, motion, [&]() -> const std::vector<Eigen::Vector3d>& { return seen; });
    avoid.execute({sweepEnd(-0.8), MoveKind::Start, 0.0, 0.0, -1});
    avoid.execute({safe, MoveKind::SafePoint, 0.0, 0.0, -1});
    avoid.execute({blocked ? sweepEnd(0.0) : sweepEnd(0.8), MoveKind::Transit, 0.0, 0.0, 0});
    RobotScanReport report;
    report.unwinds = 2;  // the policy's count of its own moves: to the safe point and back from it
    avoid.finish(report);
    EXPECT_EQ(report.avoidance->viaSafePoint, blocked ? 1u : 0u);
    EXPECT_EQ(report.unwinds, blocked ? 2u : 0u) << blocked;
  }
}

// The pipe scanned all round with the avoidance (robot study row, base (0, -700, -300), d = 6 mm): no
// joint turns more than pi in any executed move. The wrist flips that the clear IK branches ask for
// turn joint 5 by just under pi from end to end; a planned path around the discovered points that
// turned it further would be an unwind the move does not need, and is planned again in a narrower box.
TEST(AvoidingRobot, ThePipeIsScannedAllRoundWithoutUnwinds) {
  SimulatedScanOptions o;
  o.step = 6.0;
  o.online = true;
  o.robot.model = "ur10e";
  o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(0.0, -700.0, -300.0));
  o.robot.motionLimit = 0.5;
  o.robot.avoidCollisions = true;
  const SimulatedScan scan = simulateScan(meshes::makePiece("pipe_with_hole"), o);
  ASSERT_TRUE(scan.robot && scan.robot->avoidance);
  EXPECT_GT(scan.robot->avoidance->plannedTransits, 0u);
  EXPECT_GT(scan.robot->avoidance->branchChanges, 0u);
  EXPECT_EQ(scan.robot->unwinds, 0u);
  EXPECT_GT(scan.coverage.coverage, 0.998);
}

TEST(AvoidanceOptions, BadValuesNameTheOption) {
  AvoidanceOptions o;
  o.margin = -1;
  EXPECT_THROW(validate(o), ParameterError);
  o = {};
  o.iterations = 0;
  EXPECT_THROW(validate(o), ParameterError);
  o = {};
  o.range = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(o), ParameterError);
}

}  // namespace
}  // namespace csfa
