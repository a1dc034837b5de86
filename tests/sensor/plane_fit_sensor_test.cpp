// Tri-laser and N x N array against exact surfaces: the accuracy plane_fit_sensor.h states.
#include "csfa/sensor/plane_fit_sensor.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "csfa/error.h"
#include "sensor/analytic_surfaces.h"

namespace csfa {
namespace {

BeamModelOptions exact() {
  BeamModelOptions o;
  o.noiseSigma = 0.0;
  return o;
}

// Sensor on the surface point `p` with true normal `n`, axis tilted from -n by `tiltDeg` about `about`.
SensorPose poseAt(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double tiltDeg = 0.0,
                  const Eigen::Vector3d& about = Eigen::Vector3d::UnitX()) {
  const Eigen::Vector3d axis = Eigen::AngleAxisd(tiltDeg * std::numbers::pi / 180.0, about) * -n;
  return {p - 30.0 * axis, axis};
}

TEST(PlaneFitSensor, GridPatternSpansTheSquareAperture) {
  const BeamPattern g = gridPattern(4);
  ASSERT_EQ(g.size(), 16u);
  EXPECT_EQ(g.front(), Eigen::Vector2d(-1, -1));
  EXPECT_EQ(g.back(), Eigen::Vector2d(1, 1));
  EXPECT_THROW(gridPattern(1), ParameterError);
  EXPECT_THROW(PlaneFitSensor(testing::AnalyticPlane({0, 0, 0}, {0, 0, 1}), exact(), BeamPattern(2)),
               ParameterError);
}

TEST(PlaneFitSensor, RecoversTiltedPlanesExactly) {
  for (int n : {0, 2, 3, 6}) {  // 0 = tri-laser
    for (double deg : {0.0, 10.0, 35.0}) {
      const double t = deg * std::numbers::pi / 180.0;
      const Eigen::Vector3d normal(0, -std::sin(t), std::cos(t));
      const testing::AnalyticPlane plane(Eigen::Vector3d(1, 2, 3), normal);
      PlaneFitSensor s(plane, exact(), n ? gridPattern(n) : triLaserPattern());
      const auto m = s.measure({Eigen::Vector3d(1, 2, 33), -Eigen::Vector3d::UnitZ()});
      ASSERT_TRUE(m) << n << " " << deg;
      EXPECT_NEAR((m->point - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 1e-9);
      EXPECT_NEAR(testing::angleDeg(m->normal, normal), 0.0, 1e-7);
      // The residual is the square root of an eigenvalue that is zero up to rounding (1e-16 mm^2).
      if (n)
        EXPECT_NEAR(s.lastResidual(), 0.0, 1e-6);
      else
        EXPECT_TRUE(std::isnan(s.lastResidual()));
    }
  }
}

// On a sphere of radius R the plane through the beams lies inside by the mean sagitta and is
// perpendicular to the axis (by symmetry), also with the axis tilted by a step's curvature.
TEST(PlaneFitSensor, SphereBiasIsTheMeanSagitta) {
  const double radius = 150.0, r = 5.0;
  const testing::AnalyticSphere sphere(Eigen::Vector3d::Zero(), radius);
  const Eigen::Vector3d p = radius * Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
  for (int n : {0, 2, 4, 8}) {
    PlaneFitSensor s(sphere, exact(), n ? gridPattern(n) : triLaserPattern());
    const double expected = n ? r * r * (n + 1) / (3.0 * (n - 1)) / radius : r * r / (2 * radius);
    for (double tilt : {0.0, 1.2}) {  // 1.2 degrees: d kappa at d = 3 mm
      const auto m = s.measure(poseAt(p, p.normalized(), tilt));
      ASSERT_TRUE(m);
      EXPECT_NEAR(sphere.distance(m->point), expected, 0.02 * expected) << n;
      EXPECT_LT(testing::angleDeg(m->normal, sphere.normalNear(m->point)), 0.01) << n << " " << tilt;
    }
  }
}

// On a cylinder three beams alias the curvature's second harmonic into a tilt of kappa r / 4
// (1.19 degrees at r = 5 mm, R = 60 mm), whatever the orientation; the symmetric grid has none.
TEST(PlaneFitSensor, CylinderNormalBiasOfThreeBeamsIsKappaROverFour) {
  const double radius = 60.0, r = 5.0;
  const testing::AnalyticCylinder cylinder(radius);
  for (double phi : {0.3, 1.0, 2.0}) {
    const Eigen::Vector3d p(7.0, radius * std::cos(phi), radius * std::sin(phi));
    const Eigen::Vector3d n = cylinder.normalNear(p);
    PlaneFitSensor tri(cylinder, exact(), triLaserPattern()), grid(cylinder, exact(), gridPattern(5));
    const auto a = tri.measure(poseAt(p, n)), b = grid.measure(poseAt(p, n));
    ASSERT_TRUE(a && b);
    const double bias = std::atan(r / (4 * radius)) * 180.0 / std::numbers::pi;
    EXPECT_NEAR(testing::angleDeg(a->normal, cylinder.normalNear(a->point)), bias, 0.03 * bias) << phi;
    EXPECT_LT(testing::angleDeg(b->normal, cylinder.normalNear(b->point)), 0.01) << phi;
    EXPECT_LT(cylinder.distance(b->point), r * r * 6 / (3.0 * 4) / (2 * radius) * 1.05);
  }
}

TEST(PlaneFitSensor, NoiseSpreadsTheArrayReadingAsStated) {
  // sigma / N at the axis, about sigma / (r sqrt(N^2 / 2)) rad for the normal (N x N beams).
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  BeamModelOptions o;
  o.noiseSigma = 0.05;
  PlaneFitSensor s(plane, o, gridPattern(4));
  double z2 = 0.0, a2 = 0.0, res = 0.0;
  const int count = 3000;
  for (int i = 0; i < count; ++i) {
    const auto m = s.measure({Eigen::Vector3d(0, 0, 30), -Eigen::Vector3d::UnitZ()});
    ASSERT_TRUE(m);
    z2 += m->point.z() * m->point.z();
    const double a = testing::angleDeg(m->normal, Eigen::Vector3d::UnitZ()) * std::numbers::pi / 180.0;
    a2 += a * a;
    res += s.lastResidual();
  }
  EXPECT_NEAR(std::sqrt(z2 / count), 0.05 / 4, 0.001);
  // Grid slope variance per axis: sigma^2 / sum(x^2), sum(x^2) = 16 r^2 5 / 9 for N = 4.
  const double slope = 0.05 / (5.0 * std::sqrt(16 * 5.0 / 9.0));
  EXPECT_NEAR(std::sqrt(a2 / count), std::sqrt(2.0) * slope, 0.1 * slope);
  EXPECT_NEAR(res / count, 0.05 * std::sqrt(13.0 / 16.0), 0.005);  // 16 points, 3 parameters
}

}  // namespace
}  // namespace csfa
