#include "csfa/sensor/tri_laser.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/raycast/embree_scene.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

// The grid plane z = 0 rotated by `tilt` about the x axis (then its normal is (0, -sin, cos)).
TriangleMesh tiltedPlane(double tilt) {
  TriangleMesh m = testing::gridPlane(100.0, 20);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (auto& v : m.vertices) v = r * v;
  return m;
}

TEST(TriLaser, BeamsAreOnTheCircleAndPerpendicularToTheAxis) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const auto offsets = beamOffsets(axis, 5.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(offsets[k].norm(), 5.0, 1e-12);
    EXPECT_NEAR(offsets[k].dot(axis), 0.0, 1e-12);
    const Eigen::Vector3d& next = offsets[(k + 1) % 3];
    EXPECT_NEAR(std::acos(offsets[k].dot(next) / 25.0), 2.0 * std::numbers::pi / 3.0, 1e-12);
  }
}

TEST(TriLaser, RecoversAFlatPlaneExactlyWithoutNoise) {
  const TriangleMesh plane = testing::gridPlane(100.0, 10, 2.0);
  const EmbreeScene scene(plane);
  TriLaserOptions o;
  o.noiseSigma = 0.0;
  TriLaser sensor(scene, o);
  const auto m = sensor.measure({Eigen::Vector3d(3, -4, 32), -Eigen::Vector3d::UnitZ()});
  ASSERT_TRUE(m);
  EXPECT_NEAR((m->point - Eigen::Vector3d(3, -4, 2)).norm(), 0.0, 1e-4);
  EXPECT_NEAR((m->normal - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-6);
}

TEST(TriLaser, RecoversTiltsSeenFromAFixedAxis) {
  // Two beams sit 5 sin(120 deg) = 4.33 mm off the tilt axis: they read 30 -+ 4.33 tan(tilt) mm, inside
  // the 25-35 mm window up to atan(5 / 4.33) = 49.1 degrees.
  for (double deg : {5.0, 15.0, 30.0, 45.0, 49.0, 49.5, 60.0}) {
    const double tilt = deg * std::numbers::pi / 180.0;
    const TriangleMesh plane = tiltedPlane(tilt);
    const BruteForceRayCaster caster(plane);
    TriLaserOptions o;
    o.noiseSigma = 0.0;
    TriLaser sensor(caster, o);
    // Straight down from 30 mm above the origin: the plane passes through the origin.
    const auto m = sensor.measure({Eigen::Vector3d(0, 0, 30), -Eigen::Vector3d::UnitZ()});
    if (deg > 49.2) {
      EXPECT_FALSE(m.has_value()) << deg;
      continue;
    }
    ASSERT_TRUE(m) << deg;
    const Eigen::Vector3d expected(0, -std::sin(tilt), std::cos(tilt));
    EXPECT_NEAR((m->normal - expected).norm(), 0.0, 1e-9) << deg;
    EXPECT_NEAR(m->point.norm(), 0.0, 1e-9) << deg;
  }
}

TEST(TriLaser, NoiseIsSeededAndSmall) {
  const TriangleMesh plane = testing::gridPlane(100.0, 4);
  const EmbreeScene scene(plane);
  TriLaserOptions o;
  o.noiseSigma = 0.01;
  o.seed = 42;
  TriLaser a(scene, o), b(scene, o);
  o.seed = 43;
  TriLaser c(scene, o);
  const SensorPose pose{Eigen::Vector3d(0, 0, 30), -Eigen::Vector3d::UnitZ()};
  double sumSq = 0.0;
  bool differs = false;
  for (int i = 0; i < 2000; ++i) {
    const auto ma = a.measure(pose), mb = b.measure(pose), mc = c.measure(pose);
    ASSERT_TRUE(ma && mb && mc);
    EXPECT_EQ(ma->point, mb->point);
    differs = differs || ma->point != mc->point;
    sumSq += ma->point.z() * ma->point.z();
  }
  EXPECT_TRUE(differs);
  // The axis point is the mean of the three ranges: sigma / sqrt(3) ~ 0.0058 mm.
  const double rms = std::sqrt(sumSq / 2000.0);
  EXPECT_NEAR(rms, 0.01 / std::sqrt(3.0), 0.001);
}

TEST(TriLaser, NoDataOffTheEdgeOrOutOfRange) {
  const TriangleMesh plane = testing::gridPlane(50.0, 5);
  const EmbreeScene scene(plane);
  TriLaser sensor(scene, TriLaserOptions{});
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(sensor.measure({Eigen::Vector3d(44, 0, 30), down}));
  EXPECT_FALSE(sensor.measure({Eigen::Vector3d(48, 0, 30), down}));  // one beam 53 mm out: misses
  EXPECT_FALSE(sensor.measure({Eigen::Vector3d(0, 0, 24), down}));   // too close
  EXPECT_FALSE(sensor.measure({Eigen::Vector3d(0, 0, 36), down}));   // too far
  EXPECT_TRUE(sensor.measure({Eigen::Vector3d(0, 0, 34), down}));
  EXPECT_FALSE(sensor.measure({Eigen::Vector3d(0, 0, 30), -down}));  // looking away
}

TEST(TriLaser, RejectsAbsurdOptions) {
  const TriangleMesh plane = testing::gridPlane(50.0, 5);
  const BruteForceRayCaster caster(plane);
  TriLaserOptions o;
  o.beamRadius = 0.0;
  EXPECT_THROW(TriLaser(caster, o), ParameterError);
  o = {};
  o.noiseSigma = -1.0;
  EXPECT_THROW(TriLaser(caster, o), ParameterError);
  o = {};
  o.beamRadius = std::nan("");
  EXPECT_THROW(TriLaser(caster, o), ParameterError);
}

// Speculative casts (TriLaser::prefetch): hints in any order, some never measured, some measured twice,
// leave every reading and the noise stream exactly as without them.
TEST(TriLaser, PrefetchedPosesReadExactlyAsUnhinted) {
  const TriangleMesh mesh = meshes::makePiece("bowl");
  const EmbreeScene scene(mesh);
  TriLaserOptions on, off;
  on.speculative = true;
  TriLaser hinted(scene, on), plain(scene, off);
  const Aabb box = boundingBox(mesh);
  const Eigen::Vector3d centre = 0.5 * (box.min + box.max);
  std::vector<SensorPose> poses;
  for (int i = 0; i < 40; ++i)
    poses.push_back({Eigen::Vector3d(centre.x() + 1.0 * i - 20.0, centre.y(), box.min.z() + 32.0 + 0.1 * i),
                     Eigen::Vector3d(0.01 * i, 0.0, -1.0)});
  hinted.prefetch(std::span(poses).first(25));
  int readings = 0;
  for (int i : {3, 0, 24, 30, 3, 7, 39, 12}) {
    const auto a = hinted.measure(poses[i]), b = plain.measure(poses[i]);
    ASSERT_EQ(a.has_value(), b.has_value()) << i;
    if (!a) continue;
    ++readings;
    EXPECT_EQ(a->point, b->point) << i;
    EXPECT_EQ(a->normal, b->normal) << i;
  }
  EXPECT_GE(readings, 5);
  EXPECT_EQ(hinted.speculation().cast, 25u);
  EXPECT_EQ(hinted.speculation().used, 5u);  // 3, 0, 24, 7, 12; the second 3 is cast again
  EXPECT_EQ(plain.speculation().cast, 0u);
  EXPECT_EQ(hinted.saveState(), plain.saveState());
}

// Whole scans through the drive loop, whose hints are the planner's newly pushed targets: with and
// without speculation the probes (targets, poses, outcomes, measured points), points and normals are
// identical, and most probes were served by a speculative cast.
void expectSameScanWithSpeculation(const std::string& piece, double step) {
  const TriangleMesh mesh = meshes::makePiece(piece);
  const EmbreeScene scene(mesh);
  const meshes::PieceInfo& info = meshes::pieceInfo(piece);
  CsfaOptions o;
  o.step = step;
  o.leafWidth = info.kappaMax > 0 ? leafWidthForCurvature(step, info.kappaMax) : leafWidthFlat(step);
  o.workspace = boundingBox(mesh).grown(50.0);
  const Aabb box = boundingBox(mesh);
  const ClosestPoint start =
      closestPoint(mesh, box.min + Eigen::Vector3d(0.3, 0.3, 0.5).cwiseProduct(box.extent()));
  const Hypothesis first{start.point, start.normal, -1};
  TriLaserOptions on, off;
  on.speculative = true;
  TriLaser a(scene, on), b(scene, off);
  const ScanResult with = testing::scanOnce(a, first, o), without = testing::scanOnce(b, first, o);
  ASSERT_EQ(with.probeCount(), without.probeCount()) << piece;
  for (std::size_t i = 0; i < with.probeCount(); ++i) {
    const ProbeRecord &p = with.probe(i), &q = without.probe(i);
    ASSERT_EQ(p.target, q.target) << piece << " probe " << i;
    ASSERT_EQ(p.pose.origin, q.pose.origin) << piece << " probe " << i;
    ASSERT_EQ(p.outcome, q.outcome) << piece << " probe " << i;
    ASSERT_EQ(p.measured, q.measured) << piece << " probe " << i;
  }
  EXPECT_EQ(with.points, without.points) << piece;
  EXPECT_EQ(with.normals, without.normals) << piece;
  EXPECT_GT(with.points.size(), 1000u) << piece;
  EXPECT_GT(a.speculation().used, with.probeCount() / 2) << piece;
  EXPECT_EQ(b.speculation().cast, 0u);
}

TEST(TriLaser, SpeculationLeavesScansIdentical) {
  expectSameScanWithSpeculation("bowl", 3.0);
  expectSameScanWithSpeculation("plate_with_voids", 3.0);
  expectSameScanWithSpeculation("saddle", 3.0);
}

}  // namespace
}  // namespace csfa
