#include "csfa/sensor/point_sensor.h"

#include <gtest/gtest.h>

#include "csfa/geometry/tangent_frame.h"
#include "csfa/sensor/plane_fit_sensor.h"
#include "csfa/sensor/tri_laser.h"
#include "sensor/analytic_surfaces.h"

namespace csfa {
namespace {

// One laser read at the tri-laser's three beam feet reads what the tri-laser reads (same noise
// stream), but from three tool positions.
TEST(PointSensor, ReadsLikeTheTriLaserFromThreePositions) {
  const testing::AnalyticSphere sphere(Eigen::Vector3d::Zero(), 150.0);
  BeamModelOptions o;
  o.noiseSigma = 0.03;
  o.seed = 8;
  PointSensor point(sphere, o);
  PlaneFitSensor tri(sphere, o, triLaserPattern());
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d n = Eigen::Vector3d(0.1 * i - 10.0, 3.0, 7.0).normalized();
    const Eigen::Vector3d axis = (-n + Eigen::Vector3d(0.01, -0.02, 0.0)).normalized();
    const SensorPose pose{150.0 * n - 30.0 * axis, axis};
    const auto a = point.measure(pose), b = tri.measure(pose);
    ASSERT_EQ(a.has_value(), b.has_value());
    if (a) {
      EXPECT_EQ(a->point, b->point);
      EXPECT_EQ(a->normal, b->normal);
    }
    const auto visited = point.lastVisitedPoses();
    ASSERT_EQ(visited.size(), 3u);
    const auto offsets = beamOffsets(axis, o.beamRadius);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR((visited[k].origin - (pose.origin + offsets[k])).norm(), 0.0, 1e-12);
      EXPECT_NEAR((visited[k].axis - axis).norm(), 0.0, 1e-12);
    }
  }
}

TEST(PointSensor, OneLaserCarriesOneMisalignment) {
  // A laser tilted from the axis reads c times the axial range at every position, with one factor
  // c = (n . axis) / (n . beam) on a plane: the readings are the true heights scaled by c, so the
  // normal is the true one with its slopes scaled by c (three lasers would each have their own c).
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), n);
  BeamModelOptions o;
  o.noiseSigma = 0.0;
  o.faults.misalignDeg = 1.5;
  PointSensor s(plane, o);
  const SensorPose pose{Eigen::Vector3d(0, 0, 30), -Eigen::Vector3d::UnitZ()};
  const auto m = s.measure(pose);
  ASSERT_TRUE(m);
  auto axialRange = [&](const Eigen::Vector3d& origin) { return n.dot(-origin) / n.dot(pose.axis); };
  const double c = (m->point - pose.origin).norm() / axialRange(pose.origin);
  EXPECT_GT(std::abs(c - 1.0), 1e-5);
  const TangentFrame f = tangentFrame(pose.axis);
  auto tangent = [&](const Eigen::Vector3d& dir) {
    return Eigen::Vector3d(dir + c * (axialRange(pose.origin + dir) - axialRange(pose.origin)) * pose.axis);
  };
  Eigen::Vector3d predicted = tangent(f.x).cross(tangent(f.y)).normalized();
  if (predicted.dot(pose.axis) > 0) predicted = -predicted;
  EXPECT_NEAR(testing::angleDeg(m->normal, predicted), 0.0, 1e-7);
  EXPECT_GT(testing::angleDeg(m->normal, n), 1e-4);
}

}  // namespace
}  // namespace csfa
