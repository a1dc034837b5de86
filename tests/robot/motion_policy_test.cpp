// The motion policy in the drive loop: agreement with the plain scan when nothing constrains the robot,
// push-back and transits under a motion limit, unreachable targets recorded (not dropped), the timing
// model.
#include "csfa/robot/motion_policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "csfa/error.h"
#include "csfa/io/parse.h"
#include "csfa/io/robot_files.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"

namespace csfa {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(MoveSeconds, TrapezoidAndTriangleProfiles) {
  const JointVector v = JointVector::Constant(2.0), a = JointVector::Constant(4.0);
  JointVector to = JointVector::Zero();
  to[2] = 1.0;  // d = v^2 / a: reaches v exactly, t = d / v + v / a = 1
  EXPECT_NEAR(moveSeconds(JointVector::Zero(), to, v, a), 1.0, 1e-12);
  to[2] = 3.0;  // cruise: 3 / 2 + 2 / 4
  EXPECT_NEAR(moveSeconds(JointVector::Zero(), to, v, a), 2.0, 1e-12);
  to[2] = 0.25;  // triangle: 2 sqrt(d / a)
  EXPECT_NEAR(moveSeconds(JointVector::Zero(), to, v, a), 0.5, 1e-12);
  to[0] = -3.0;  // synchronous: the slowest joint sets the time
  EXPECT_NEAR(moveSeconds(JointVector::Zero(), to, v, a), 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(moveSeconds(to, to, v, a), 0.0);
}

// A move counts as an unwind when one joint travels more than pi along it, the waypoints of a planned
// path counting with the move they lead to: two waypoint legs of 2 rad in joint 4 are one unwind though
// neither leg is, a single 3.5 rad step is one, steps of 1 rad and a path of 0.5 + 2.5 rad are none.
TEST(CountUnwinds, WaypointsCountWithTheMoveTheyLeadTo) {
  const auto q4 = [](double v) {
    JointVector q = JointVector::Zero();
    q[3] = v;
    return q;
  };
  const std::vector<RobotMove> moves = {
      {q4(5.0), MoveKind::Start, 0.0, 0.0, -1},     // no motion counted to the start
      {q4(3.0), MoveKind::Transit, 0.0, 0.0, -1},   // waypoint: -2
      {q4(1.0), MoveKind::Transit, 0.0, 0.0, 0},    // -2: the path travels 4 > pi
      {q4(2.0), MoveKind::Step, 0.0, 0.0, 1},       // 1
      {q4(-1.5), MoveKind::Step, 0.0, 0.0, 2},      // 3.5 > pi
      {q4(-1.0), MoveKind::Transit, 0.0, 0.0, -1},  // waypoint: 0.5
      {q4(1.5), MoveKind::Transit, 0.0, 0.0, 3},    // 2.5: the path travels 3 < pi
      {q4(2.5), MoveKind::Step, 0.0, 0.0, 4},
  };
  EXPECT_EQ(countUnwinds(q4(0.0), moves), 2u);
  // Each move alone is below pi except the 3.5 rad step: counted one by one, one unwind.
  std::size_t single = 0;
  for (std::size_t i = 1; i < moves.size(); ++i)
    single += (moves[i].q - moves[i - 1].q).cwiseAbs().maxCoeff() > kPi ? 1u : 0u;
  EXPECT_EQ(single, 1u);
  // A path that turns out and back (net 0) still travels 4 rad.
  const std::vector<RobotMove> outAndBack = {{q4(2.0), MoveKind::Transit, 0.0, 0.0, -1},
                                             {q4(0.0), MoveKind::Transit, 0.0, 0.0, 0}};
  EXPECT_EQ(countUnwinds(q4(0.0), outAndBack), 1u);
}

TEST(MotionCost, WeightedL1) {
  const JointVector w = (JointVector() << 1, 2, 0, 0, 0, 0.5).finished();
  const JointVector from = JointVector::Zero();
  const JointVector to = (JointVector() << -1, 1, 5, 5, 5, 2).finished();
  EXPECT_DOUBLE_EQ(motionCost(from, to, w), 1 + 2 + 1);
}

struct PlateSetup {
  TriangleMesh mesh = meshes::flatPlate(120, 120, 5);
  SimulatedScanOptions scan;
  RobotSetup& robot = scan.robot;
  MotionOptions& motion = scan.robot.motion;
  PlateSetup() {
    scan.step = 6.0;
    scan.kappa = 0.0;
    scan.sensor.beams.noiseSigma = 0.0;
    robot.model = "ur10e";
    robot.base = Eigen::Isometry3d::Identity();
    robot.base->translation() = Eigen::Vector3d(-650.0, 0.0, -300.0);
  }
  PlateSetup(const PlateSetup&) = delete;
  Ur10e arm() const { return Ur10e(ur10eOptions(robot)); }
};

void expectMovesReachTargets(const Ur10e& robot, const RobotScanReport& report, const ScanResult& scan) {
  for (const RobotMove& m : report.moves) {
    if (m.probe < 0) continue;
    const SensorPose& p = scan.probe(static_cast<std::size_t>(m.probe)).pose;
    const Eigen::Isometry3d t = robot.toolPose(m.q);
    EXPECT_LT((t.translation() - p.origin).norm(), 1e-6);
    EXPECT_LT((t.linear().col(2) - p.axis).norm(), 1e-9);
  }
}

TEST(RobotScan, UnconstrainedRobotReproducesThePlainScan) {
  PlateSetup s;
  s.robot.motionLimit = 0.0;  // none
  SimulatedScanOptions noRobot = s.scan;
  noRobot.robot = {};
  SimulatedScan plain = simulateScan(s.mesh, noRobot);
  const SimulatedScan withRobot = simulateScan(s.mesh, s.scan);
  const SimulatedScan& r = withRobot;
  ASSERT_TRUE(r.robot->startReachable);
  EXPECT_TRUE(r.robot->unreachable.empty());
  EXPECT_EQ(r.robot->transits, 0u);
  EXPECT_EQ(r.robot->pushBacks, 0u);
  ASSERT_EQ(withRobot.scan.probeCount(), plain.scan.probeCount());
  for (std::size_t i = 0; i < plain.scan.probeCount(); ++i)
    EXPECT_EQ(withRobot.scan.probe(i).target, plain.scan.probe(i).target) << i;
  EXPECT_EQ(withRobot.scan.points.size(), plain.scan.points.size());
  EXPECT_DOUBLE_EQ(r.unreachableArea, 0.0);
  EXPECT_EQ(r.robot->reachable, plain.scan.probeCount());
  EXPECT_EQ(r.robot->moves.size(), plain.scan.probeCount() + 1);  // + the start configuration
  expectMovesReachTargets(s.arm(), *r.robot, withRobot.scan);
  // Bookkeeping: travel, time and dwell add up from the moves.
  double seconds = 0, cost = 0;
  JointVector travel = JointVector::Zero();
  for (std::size_t i = 1; i < r.robot->moves.size(); ++i) {
    seconds += r.robot->moves[i].seconds;
    cost += r.robot->moves[i].cost;
    travel += (r.robot->moves[i].q - r.robot->moves[i - 1].q).cwiseAbs();
  }
  EXPECT_NEAR(seconds, r.robot->motionSeconds, 1e-9);
  EXPECT_NEAR(cost, r.robot->weightedTravel, 1e-9);
  EXPECT_LT((travel - r.robot->travel).norm(), 1e-9);
  EXPECT_NEAR(r.robot->dwellSeconds, s.motion.dwell * static_cast<double>(r.robot->reachable), 1e-12);
}

TEST(RobotScan, MotionLimitPushesBackAndTransitsThroughTheSafePoint) {
  PlateSetup s;
  s.robot.motionLimit = 0.02;  // rad: about a 6 mm step at ~700 mm reach; backtracking exceeds it
  s.motion.candidates = 4;
  const SimulatedScan out = simulateScan(s.mesh, s.scan);
  const SimulatedScan& r = out;
  const Ur10e robot = s.arm();
  EXPECT_GT(r.robot->pushBacks, 0u);
  EXPECT_GT(r.robot->pushBackPicks, 0u);
  EXPECT_GT(r.robot->transits, 0u);
  EXPECT_EQ(r.robot->transitsWithoutSafePoint, 0u);
  std::size_t transits = 0;
  for (std::size_t i = 1; i < r.robot->moves.size(); ++i) {
    const RobotMove& m = r.robot->moves[i];
    if (m.kind == MoveKind::Step || m.kind == MoveKind::PushBackPick) {
      EXPECT_LE(m.cost, *s.robot.motionLimit + 1e-12);
    }
    if (m.kind == MoveKind::Transit) {
      ++transits;
      ASSERT_EQ(r.robot->moves[i - 1].kind, MoveKind::SafePoint);
      // The safe point: tool pointing down above the workspace top.
      const Eigen::Isometry3d t = robot.toolPose(r.robot->moves[i - 1].q);
      EXPECT_NEAR(t.translation().z(), out.workspace.max.z() + s.motion.retractHeight, 1e-6);
      EXPECT_LT((t.linear().col(2) + Eigen::Vector3d::UnitZ()).norm(), 1e-9);
    }
  }
  EXPECT_EQ(transits, r.robot->transits);
  expectMovesReachTargets(robot, *r.robot, out.scan);
  // Reordering does not lose surface: coverage matches the unconstrained scan within a few samples.
  EXPECT_GT(out.coverage.coverage, 0.97);
  EXPECT_DOUBLE_EQ(r.unreachableArea, 0.0);  // everything was reachable
}

TEST(RobotScan, JointLimitsLeaveUnreachableSurfaceRecorded) {
  PlateSetup s;
  SimulatedScanOptions o = s.scan;
  o.evaluate = false;
  const double q1 = simulateScan(s.mesh, o).robot->moves.at(0).q[0];
  // Base joint restricted to a narrow sector about the start: the plate outside it cannot be reached.
  s.robot.lower[0] = q1 - 0.05;
  s.robot.upper[0] = q1 + 0.05;
  const SimulatedScan out = simulateScan(s.mesh, s.scan);
  const SimulatedScan& r = out;
  ASSERT_TRUE(r.robot->startReachable);
  EXPECT_FALSE(r.robot->unreachable.empty());
  EXPECT_GT(r.unreachableArea, 0.1 * out.coverage.area);
  // A subset of the uncovered surface, and most of it (the rest is the rim band of the plate).
  const double uncovered = (1.0 - out.coverage.rawCoverage) * out.coverage.area;
  EXPECT_LE(r.unreachableArea, uncovered + 1e-6);
  EXPECT_GT(r.unreachableArea, 0.5 * uncovered);
  EXPECT_EQ(out.scan.probeCount(), r.robot->reachable + r.robot->unreachable.size());
  const Ur10e robot = s.arm();
  for (const RobotMove& m : r.robot->moves) EXPECT_TRUE(m.q[0] >= q1 - 0.05 && m.q[0] <= q1 + 0.05);
  expectMovesReachTargets(robot, *r.robot, out.scan);
}

TEST(RobotScan, BaseFarAwayReportsInsteadOfFailing) {
  PlateSetup s;
  s.robot.base->translation() = Eigen::Vector3d(-3000.0, 0.0, -300.0);
  SimulatedScan out;
  ASSERT_NO_THROW(out = simulateScan(s.mesh, s.scan));
  const SimulatedScan& r = out;
  EXPECT_FALSE(r.robot->startReachable);
  EXPECT_EQ(r.robot->reachable, 0u);
  EXPECT_EQ(r.robot->unreachable.size(), 1u);
  EXPECT_TRUE(out.scan.points.empty());
  EXPECT_EQ(r.unreachableSamples, out.coverage.samples);  // nothing found: all of it is lost to reach
  EXPECT_NEAR(r.unreachableArea, out.coverage.area, 1e-6);
}

TEST(RobotScan, FilesHaveOneRowPerMoveAndTarget) {
  PlateSetup s;
  s.robot.motionLimit = 0.02;
  SimulatedScanOptions o = s.scan;
  o.evaluate = false;
  const SimulatedScan r = simulateScan(s.mesh, o);
  const auto dir = std::filesystem::temp_directory_path() / "csfa_robot_scan_test";
  std::filesystem::create_directories(dir);
  writeJointsCsv(dir / "joints.csv", *r.robot);
  writeRoboDkCsv(dir / "path_robodk.csv", *r.robot);
  auto lines = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::size_t n = 0;
    for (std::string line; std::getline(in, line);) ++n;
    return n;
  };
  EXPECT_EQ(lines(dir / "joints.csv"), r.robot->moves.size() + 1);
  EXPECT_EQ(lines(dir / "path_robodk.csv"), r.robot->reachable);
  std::filesystem::remove_all(dir);
}

TEST(RobotScan, BadOptionsThrowTypedErrors) {
  MotionOptions m;
  m.motionLimit = 0.0;
  EXPECT_THROW(validate(m), ParameterError);
  m = {};
  m.weights = JointVector::Zero();
  EXPECT_THROW(validate(m), ParameterError);
  m = {};
  m.acceleration[3] = -1.0;
  EXPECT_THROW(validate(m), ParameterError);
  Ur10eOptions u;
  u.lower[2] = 1.0;
  u.upper[2] = 0.0;
  EXPECT_THROW(Ur10e{u}, ParameterError);
  RobotSetup setup;
  setup.model = "ur10e";
  EXPECT_THROW(validate(setup), ParameterError);  // no base
  setup.model = "kuka";
  EXPECT_THROW(validate(setup), ParameterError);
  EXPECT_THROW(parseJointVector("1,2,3,4,5", "--joint-weights"), ParameterError);
  EXPECT_EQ(parseJointVector("1,2,3,4,5,6", "--joint-weights")[5], 6.0);
  EXPECT_THROW(parsePose("1,2", "--base"), ParameterError);
  EXPECT_THROW(parsePose("1,2,x", "--base"), ParameterError);
  const Eigen::Isometry3d p = parsePose("1,2,3,0,0," + std::to_string(kPi / 2), "--base");
  EXPECT_NEAR(p.translation().z(), 3.0, 1e-12);
  EXPECT_LT((p.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-6);
}

}  // namespace
}  // namespace csfa
