// The avoidance's environmental sensing (robot/range_camera.h): the range camera returns points on the
// surface it images, thinned and repeatable for a seed; a measuring pose against surface that only the
// camera has seen is refused; on a small bowl where the avoidance without it still measures from poses
// that touch the part, with it no measuring pose touches. The true check counts the readings taken in
// contact and leaves them out of the clear coverage.
#include "csfa/robot/range_camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <span>
#include <tuple>

#include "csfa/meshes/test_pieces.h"
#include "csfa/metrics/coverage.h"
#include "csfa/raycast/embree_scene.h"
#include "csfa/robot/collision_model.h"
#include "csfa/robot/motion_policy.h"
#include "csfa/robot/robot_setup.h"
#include "csfa/robot/transit_planner.h"
#include "csfa/scan/simulated_scan.h"
#include "support/list_planner.h"
#include "support/small_bowl_scan.h"

namespace csfa {
namespace {

constexpr double kStandoff = 30.0;

JointVector down(double q1) {
  return (JointVector() << q1, -1.2, 1.6, -1.97, -1.5707963267948966, 0.0).finished();
}

TriangleMesh plateAt(const Eigen::Vector3d& centre, double size) {
  TriangleMesh m = meshes::flatPlate(size, size, 5.0);
  const Aabb b = boundingBox(m);
  const Eigen::Vector3d shift = centre - 0.5 * (b.min + b.max);
  for (Eigen::Vector3d& v : m.vertices) v += shift;
  return m;
}

TEST(RangeCamera, ViewsReturnThinnedPointsOnTheSurfaceAndRepeatForASeed) {
  const TriangleMesh plate = plateAt(Eigen::Vector3d(0, 0, 0), 200.0);
  const EmbreeScene scene(plate);
  const Aabb box{Eigen::Vector3d(-120, -120, -20), Eigen::Vector3d(120, 120, 20)};
  RangeCameraOptions o;
  o.noise = 0.0;
  const std::vector<CameraView> views = cellViews(box, o.views, 100.0);
  ASSERT_EQ(views.size(), o.views);
  RangeCamera camera(scene, o, 7);
  std::vector<Eigen::Vector3d> all;
  for (const CameraView& v : views) {
    const std::vector<Eigen::Vector3d> pts = camera.view(v);
    all.insert(all.end(), pts.begin(), pts.end());
  }
  ASSERT_GT(all.size(), 500u);
  std::set<std::tuple<long, long, long>> cells;
  for (const Eigen::Vector3d& p : all) {
    EXPECT_NEAR(p.z(), 0.0, 1e-3);  // on the plate (no noise; the ray caster is single precision)
    EXPECT_LE(p.head<2>().cwiseAbs().maxCoeff(), 100.0 + 1e-3);
    EXPECT_TRUE(cells
                    .insert({std::lround(std::floor(p.x() / o.cell)), std::lround(std::floor(p.y() / o.cell)),
                             std::lround(std::floor(p.z() / o.cell))})
                    .second);  // one point per cell
  }
  // The whole plate is in view: every 10 mm square of it holds a point.
  for (double x = -95; x < 100; x += 10)
    for (double y = -95; y < 100; y += 10) {
      bool near = false;
      for (const Eigen::Vector3d& p : all) near = near || (p - Eigen::Vector3d(x, y, 0)).norm() < 10.0;
      EXPECT_TRUE(near) << x << "," << y;
    }
  // The same view again adds nothing; a range shorter than the distance sees nothing.
  EXPECT_TRUE(camera.view(views[0]).empty());
  RangeCameraOptions shortRange = o;
  shortRange.range = 50.0;
  RangeCamera blind(scene, shortRange, 7);
  EXPECT_TRUE(blind.view(views[0]).empty());
  // With noise: the same seed gives the same points, another seed others, all within 5 sigma.
  RangeCameraOptions noisy;
  RangeCamera a(scene, noisy, 3), b(scene, noisy, 3), c(scene, noisy, 4);
  const std::vector<Eigen::Vector3d> pa = a.view(views[1]), pb = b.view(views[1]), pc = c.view(views[1]);
  ASSERT_FALSE(pa.empty());
  EXPECT_EQ(pa, pb);
  EXPECT_NE(pa, pc);
  for (const Eigen::Vector3d& p : pa) EXPECT_LT(std::abs(p.z()), 5.0 * noisy.noise / std::sin(0.1) + 1e-9);
}

TEST(RangeCamera, APoseAgainstSurfaceOnlyTheCameraHasSeenIsRefused) {
  const ArmGeometry geometry;
  SimulatedUr10e arm{Ur10eOptions{}, down(0.6)};
  const Ur10e& k = arm.kinematics();
  const JointVector q = down(0.0);
  // A plate across the tool axis at the TCP: the head's end rests on it (true contact).
  const Eigen::Vector3d tcp = k.toolPose(q).translation();
  const TriangleMesh plate = plateAt(tcp, 120.0);
  ASSERT_LT(ArmObstacle::fromMesh(plate).clearance(k, q, geometry), geometry.contactTolerance);
  const EmbreeScene scene(plate);
  const Aabb workspace{tcp - Eigen::Vector3d(100, 100, 40), tcp + Eigen::Vector3d(100, 100, 40)};
  const std::vector<Eigen::Vector3d> nothing;  // nothing discovered by the scanning sensor
  const auto discovered = [&]() -> const std::vector<Eigen::Vector3d>& { return nothing; };
  MotionOptions motion;
  AvoidanceOptions options;
  // Without a scene (or with no views) the pose is admitted: nothing known is near it.
  {
    AvoidingRobot blind(arm, {geometry, options, &scene}, motion, discovered, Aabb{});
    EXPECT_EQ(blind.admit(q), std::optional<JointVector>(q));
    options.camera.views = 0;
    AvoidingRobot off(arm, {geometry, options, &scene}, motion, discovered, workspace);
    EXPECT_EQ(off.admit(q), std::optional<JointVector>(q));
  }
  options.camera.views = 5;
  AvoidingRobot seeing(arm, {geometry, options, &scene}, motion, discovered, workspace);
  EXPECT_FALSE(seeing.admit(q));  // every IK branch puts the head on the plate
  // A pose 60 mm above the plate is still admitted: the camera's points are the plate, not a box.
  JointVector above = q;
  {
    const std::vector<JointVector> sols =
        k.solveAxis(tcp - 60.0 * k.toolPose(q).linear().col(2), k.toolPose(q).linear().col(2), q);
    ASSERT_FALSE(sols.empty());
    above = sols.front();
    for (const JointVector& s : sols)
      if ((s - q).cwiseAbs().sum() < (above - q).cwiseAbs().sum()) above = s;
  }
  ASSERT_GE(ArmObstacle::fromMesh(plate).clearance(k, above, geometry), 40.0);
  EXPECT_TRUE(seeing.admit(above));
  RobotScanReport report;
  seeing.finish(report);
  ASSERT_TRUE(report.avoidance);
  EXPECT_EQ(report.avoidance->cameraViews, 5u);
  EXPECT_GT(report.avoidance->cameraPoints, 0u);
}

using testing::ListPlanner;

TEST(RangeCamera, SeenSurfaceIsHandedOutOnceNearestFirstAwayFromWhatIsDiscovered) {
  const ArmGeometry geometry;
  SimulatedUr10e arm{Ur10eOptions{}, down(0.6)};
  const Eigen::Vector3d centre =
      arm.kinematics().toolPose(down(0.0)).translation() - Eigen::Vector3d(0, 0, 30);
  const TriangleMesh plate = plateAt(centre, 160.0);
  const EmbreeScene scene(plate);
  const Aabb workspace{centre - Eigen::Vector3d(100, 100, 40), centre + Eigen::Vector3d(100, 100, 40)};
  const std::vector<Eigen::Vector3d> discovered{centre};
  AvoidanceOptions above;  // the one view from above: every normal seen points up
  above.camera.views = 1;
  AvoidingRobot robot(
      arm, {geometry, above, &scene}, MotionOptions{},
      [&]() -> const std::vector<Eigen::Vector3d>& { return discovered; }, workspace);
  std::vector<Robot::SeenPoint> all;
  double last = 0.0;
  for (int round = 0; round < 3; ++round) {
    const std::vector<Robot::SeenPoint> got = robot.seenSurface(centre, 40.0, 10.0, 5);
    ASSERT_EQ(got.size(), 5u);
    for (const Robot::SeenPoint& p : got) {
      const double d = (p.point - centre).norm();
      EXPECT_LE(d, 40.0);
      EXPECT_GT(d, 10.0);          // not within `apart` of the discovered point
      EXPECT_GE(d, last - 1e-12);  // nearest first, across calls too
      last = d;
      EXPECT_NEAR(p.point.z(), centre.z(), 3.0);  // on the plate, within the range noise
      EXPECT_GT(p.normal.dot(Eigen::Vector3d::UnitZ()), std::cos(10.0 * 3.141592653589793 / 180.0));
      for (const Robot::SeenPoint& q : all) EXPECT_GT((q.point - p.point).norm(), 0.0);  // each once
      all.push_back(p);
    }
  }
}

TEST(RangeCamera, ASkippedTargetIsFollowedBySeenSurfaceBeyondIt) {
  const ArmGeometry geometry;
  SimulatedUr10e arm{Ur10eOptions{}, down(0.6)};
  const Ur10e& k = arm.kinematics();
  // The blocked target: a discovered point at its TCP (every pose there has the head on it), on a plate
  // the camera sees.
  const Eigen::Isometry3d tcp = k.toolPose(down(0.0));
  const Eigen::Vector3d axis = tcp.linear().col(2);
  const Hypothesis blocked{tcp.translation() + kStandoff * axis, -axis, -1};
  const TriangleMesh plate = plateAt(blocked.point, 200.0);
  const EmbreeScene scene(plate);
  const Aabb workspace{blocked.point - Eigen::Vector3d(120, 120, 40),
                       blocked.point + Eigen::Vector3d(120, 120, 40)};
  const std::vector<Eigen::Vector3d> discovered{tcp.translation()};
  MotionOptions motion;
  for (const std::size_t seen : {std::size_t{0}, std::size_t{4}}) {
    motion.refusedSeen = seen;
    SimulatedUr10e at{Ur10eOptions{}, down(0.6)};
    AvoidanceOptions above;  // the one view from above (the plate's underside is not offered)
    above.camera.views = 1;
    AvoidingRobot robot(
        at, {geometry, above, &scene}, motion,
        [&]() -> const std::vector<Eigen::Vector3d>& { return discovered; }, workspace);
    MotionPolicy policy(robot, motion, workspace, kStandoff, 10.0);
    ASSERT_TRUE(policy.start(
        poseFor(Hypothesis{k.toolPose(down(0.6)).translation() + kStandoff * axis, -axis, -1}, kStandoff)));
    ListPlanner planner({blocked});
    const std::optional<MotionPolicy::Pick> pick = policy.next(planner);
    ASSERT_FALSE(planner.reported.empty());
    EXPECT_EQ((planner.reported[0].target - blocked.point).norm(), 0.0);  // skipped: no data
    EXPECT_FALSE(planner.reported[0].data);
    const RobotScanReport report = policy.finish();
    if (seen == 0) {
      EXPECT_FALSE(pick);  // nothing beyond it: the scan would end here
      EXPECT_EQ(report.hypothesisedBeyond, 0u);
      continue;
    }
    // The camera's points near it go on: one of them is measured, on the plate with its normal up.
    ASSERT_TRUE(pick);
    EXPECT_GT(report.hypothesisedBeyond, 0u);
    EXPECT_NEAR(pick->target.point.z(), blocked.point.z(), 3.0);
    EXPECT_GT((pick->target.point - blocked.point).norm(), 10.0);
    EXPECT_GT(pick->target.normal.dot(-axis), std::cos(10.0 * 3.141592653589793 / 180.0));
    PointObstacle obstacle(AvoidanceOptions{}.margin);
    obstacle.add(discovered);
    EXPECT_GE(obstacle.clearance(k, robot.configuration(), geometry), geometry.contactTolerance);
  }
}

// The probes measured at a configuration in contact with the mesh, found here move by move.
std::set<std::int64_t> contactProbes(const TriangleMesh& mesh, const SimulatedScan& s,
                                     const RobotSetup& setup) {
  const ArmObstacle truth = ArmObstacle::fromMesh(mesh);
  const Ur10e arm(ur10eOptions(setup));
  std::set<std::int64_t> out;
  for (const RobotMove& m : s.robot->moves)
    if (m.probe >= 0 && truth.clearance(arm, m.q, setup.geometry) < setup.geometry.contactTolerance)
      out.insert(m.probe);
  return out;
}

TEST(RangeCamera, SmallBowlScanMeasuresFromNoPoseThatTouchesThePart) {
  const TriangleMesh mesh = meshes::bowl(80.0);
  const SimulatedScanOptions o = testing::smallBowlAvoidingScan();
  SimulatedScanOptions blind = o;
  blind.robot.avoidance.camera.views = 0;
  const SimulatedScan seen = simulateScan(mesh, o), unseen = simulateScan(mesh, blind);
  ASSERT_TRUE(seen.robot && seen.robot->avoidance && unseen.robot);
  // Without the camera, poses clear of everything discovered still touch the bowl not yet discovered.
  EXPECT_GT(contactProbes(mesh, unseen, blind.robot).size(), 0u);
  EXPECT_GT(seen.robot->avoidance->cameraPoints, 0u);
  EXPECT_EQ(contactProbes(mesh, seen, o.robot).size(), 0u);
  EXPECT_GE(seen.coverage.coverage, unseen.coverage.coverage - 0.01);
}

TEST(TrueCollisions, ReadingsTakenInContactWithThePartDoNotCountTowardsTheClearCoverage) {
  // The paper's motion-limit policy on the small bowl measures from poses inside the bowl's wall; the
  // check counts them and leaves their points out of coverage_clear. The avoiding scan has none.
  const TriangleMesh mesh = meshes::bowl(80.0);
  SimulatedScanOptions avoiding = testing::smallBowlAvoidingScan();
  avoiding.robot.checkCollisions = true;
  SimulatedScanOptions limited = avoiding;
  limited.robot.avoidCollisions = false;
  const SimulatedScan a = simulateScan(mesh, avoiding), m = simulateScan(mesh, limited);
  ASSERT_TRUE(a.robot && a.robot->truth && m.robot && m.robot->truth);
  const ScanCollisions& t = *m.robot->truth;
  const std::set<std::int64_t> inside = contactProbes(mesh, m, limited.robot);
  ASSERT_GT(inside.size(), 0u);
  EXPECT_EQ(t.measuringContacts, inside.size());
  EXPECT_EQ(std::set<std::int64_t>(t.contactProbes.begin(), t.contactProbes.end()), inside);
  // The clear coverage is the coverage of the other probes' points, on the scan's own ground truth.
  std::vector<Eigen::Vector3d> kept;
  std::int64_t probe = 0;
  for (const ProbeRecord& p : m.scan.probeRecords())
    if (!inside.count(probe++) && p.outcome == ProbeOutcome::Surface) kept.push_back(p.measured);
  CoverageOptions c = limited.coverage;
  c.step = limited.step;
  c.rimBand = limited.sensor.beams.beamRadius;
  EXPECT_DOUBLE_EQ(t.clearCoverage, evaluateCoverage(mesh, kept, c).coverage);
  EXPECT_LT(t.clearCoverage, m.coverage.coverage - 0.01);
  EXPECT_EQ(a.robot->truth->measuringContacts, 0u);
  EXPECT_EQ(a.robot->truth->clearCoverage, a.coverage.coverage);
}

}  // namespace
}  // namespace csfa
