#include "csfa/sensor/line_sensor.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "csfa/error.h"
#include "csfa/geometry/tangent_frame.h"
#include "sensor/analytic_surfaces.h"

namespace csfa {
namespace {

BeamModelOptions exact() {
  BeamModelOptions o;
  o.noiseSigma = 0.0;
  return o;
}

SensorPose poseFor(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  return {point + 30.0 * normal, -normal};
}

struct WalkError {
  double point = 0.0, normal = 0.0;  // largest errors, mm and degrees
  int readings = 0;
};

// What the planner does, three generations deep: from each reading step d along +-x, +-y of its
// tangent frame, put the sensor along the reading's normal and measure. `distance` and `truth` give
// the exact surface distance and normal near a point.
WalkError walk(Sensor& s, const Eigen::Vector3d& start, const Eigen::Vector3d& startNormal, double d,
               const std::function<double(const Eigen::Vector3d&)>& distance,
               const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& truth, bool crossed) {
  WalkError e;
  std::vector<Measurement> generation{*s.measure(poseFor(start, startNormal))};
  for (int g = 0; g < 3; ++g) {
    std::vector<Measurement> next;
    for (const Measurement& m : generation) {
      const TangentFrame f = tangentFrame(m.normal);
      for (const Eigen::Vector3d& dir : {f.x, Eigen::Vector3d(-f.x), f.y, Eigen::Vector3d(-f.y)}) {
        const auto child = s.measure(poseFor(m.point + d * dir, m.normal));
        if (!child) continue;
        EXPECT_EQ(s.lastVisitedPoses().size(), crossed ? 2u : 0u) << "a child found no parent";
        e.point = std::max(e.point, distance(child->point));
        e.normal = std::max(e.normal, testing::angleDeg(child->normal, truth(child->point)));
        ++e.readings;
        if (g < 2) next.push_back(*child);
      }
    }
    generation = next;
  }
  return e;
}

TEST(LineSensor, FirstReadingCrossesTwoLinesThenChildrenUseTheParent) {
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, -0.2, 1.0));
  LineSensor s(plane, exact(), LineSensorOptions{5});
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  const SensorPose start{30.0 * Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  const auto first = s.measure(start);
  ASSERT_TRUE(first);
  ASSERT_EQ(s.lastVisitedPoses().size(), 2u);  // two readings at one pose
  EXPECT_EQ(s.lastVisitedPoses()[0].origin, start.origin);
  EXPECT_EQ(s.crossedReadings(), 1u);
  EXPECT_NEAR(first->point.norm(), 0.0, 1e-9);
  EXPECT_NEAR(testing::angleDeg(first->normal, n), 0.0, 1e-7);
  const auto child = s.measure(poseFor(first->point + 3.0 * tangentFrame(first->normal).x, first->normal));
  ASSERT_TRUE(child);
  EXPECT_TRUE(s.lastVisitedPoses().empty());
  EXPECT_EQ(s.crossedReadings(), 1u);
  EXPECT_NEAR(testing::angleDeg(child->normal, n), 0.0, 1e-7);
  // A pose far from every stored line has no parent.
  ASSERT_TRUE(s.measure(poseFor(Eigen::Vector3d(40, 0, -4), n)));
  EXPECT_EQ(s.crossedReadings(), 2u);
}

// On a sphere the normal section's twist is zero, so the parent's tangent is a tangent at the new point
// to first order: error second order (below 0.05 degrees, against d kappa = 1.1 degrees for the
// parent's own normal). The point lies off by the mean sagitta of the line, kappa r^2 (N+1) / (6(N-1)).
TEST(LineSensor, WalksASphereWithinItsStatedAccuracy) {
  const int n = 9;
  const double r = 5.0, sag = r * r * (n + 1) / (6.0 * (n - 1));
  const testing::AnalyticSphere sphere(Eigen::Vector3d::Zero(), 150.0);
  LineSensor a(sphere, exact(), LineSensorOptions{n});
  const Eigen::Vector3d p = 150.0 * Eigen::Vector3d(0.2, 0.5, 0.8).normalized();
  const WalkError es = walk(
      a, p, p.normalized(), 3.0, [&](const Eigen::Vector3d& q) { return sphere.distance(q); },
      [&](const Eigen::Vector3d& q) { return sphere.normalNear(q); }, false);
  EXPECT_GT(es.readings, 80);
  EXPECT_LT(es.normal, 0.05);
  EXPECT_LT(es.point, 1.05 * sag / 150.0);
}

// A 60 mm cylinder whose axis is 30 degrees off the tangent frame's x: steps across the parent's line
// miss the twist II(s, u) = kappa sin(60 deg) / 2, so the normal is off by up to d kappa / 2 (1.43
// degrees at d = 3 mm); two crossed lines at one pose see it and stay second-order exact.
TEST(LineSensor, ParentLineMissesTheTwistCrossedLinesDoNot) {
  const int n = 9;
  const double radius = 60.0, d = 3.0, bound = d / (2 * radius) * 180.0 / std::numbers::pi;
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(std::numbers::pi / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const testing::AnalyticCylinder cylinder(radius, rot);
  const Eigen::Vector3d q = rot * Eigen::Vector3d(3.0, 60.0 * std::cos(1.5), 60.0 * std::sin(1.5));
  auto run = [&](bool cross) {
    LineSensor s(cylinder, exact(), LineSensorOptions{n, 0.0, cross});
    return walk(
        s, q, cylinder.normalNear(q), d, [&](const Eigen::Vector3d& x) { return cylinder.distance(x); },
        [&](const Eigen::Vector3d& x) { return cylinder.normalNear(x); }, cross);
  };
  const WalkError parent = run(false), crossed = run(true);
  EXPECT_GT(parent.readings, 80);
  EXPECT_LT(parent.normal, 1.05 * bound);
  EXPECT_GT(parent.normal, 0.5 * bound);
  EXPECT_GT(crossed.readings, 80);
  EXPECT_LT(crossed.normal, 0.05);
  const double sag = 5.0 * 5.0 * (n + 1) / (6.0 * (n - 1)) / radius;
  EXPECT_LT(std::max(parent.point, crossed.point), 1.05 * sag);
}

TEST(LineSensor, RejectsAbsurdOptions) {
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  EXPECT_THROW(LineSensor(plane, exact(), LineSensorOptions{1}), ParameterError);
  EXPECT_THROW(LineSensor(plane, exact(), LineSensorOptions{5, -1.0}), ParameterError);
}

}  // namespace
}  // namespace csfa
