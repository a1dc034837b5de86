// The tri-laser's roll (SensorPose::roll): a pose without one places the beams exactly as before, a
// roll turns the beam triangle about the axis, and at a sharp convex edge the turned triangle reads
// the face nearer the edge than the frame's own turn can, in both tri-lasers (TriLaser and the
// plane-fit one the scans use, sensor_model.h).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <numbers>

#include "csfa/geometry/tangent_frame.h"
#include "csfa/raycast/embree_scene.h"
#include "csfa/sensor/plane_fit_sensor.h"
#include "csfa/sensor/tri_laser.h"

namespace csfa {
namespace {

constexpr double kPi = std::numbers::pi;

bool sameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0;
}

TEST(TriLaserRoll, NoRollIsTheFramesPatternBitForBit) {
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(0.3, -0.5, 0.8).normalized(), Eigen::Vector3d(0, 0, -1),
                                      Eigen::Vector3d(-0.9, 0.1, 0.2).normalized()}) {
    const auto plain = beamOffsets(axis, 5.0), rolled = beamOffsets(axis, 5.0, 0.0);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(sameBits(plain[k], rolled[k])) << k;
  }
}

TEST(TriLaserRoll, RollTurnsTheTriangleAboutTheAxis) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const auto plain = beamOffsets(axis, 5.0);
  for (const double roll : {0.4, -1.3, 2.0, 5.9}) {
    const auto rolled = beamOffsets(axis, 5.0, roll);
    const Eigen::AngleAxisd turn(roll, axis);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR((rolled[k] - turn * plain[k]).norm(), 0.0, 1e-12) << roll;
  }
  // A third of a turn moves each beam onto the next one's place.
  const auto third = beamOffsets(axis, 5.0, 2.0 * kPi / 3.0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR((third[k] - plain[(k + 1) % 3]).norm(), 0.0, 1e-12) << k;
}

// A convex edge along y of two faces with normals turned by `turnDeg`: face A leaves the edge along
// -x' (the edge's own x turned so that face A's normal is +z), face B folds away under it. Only face A
// faces the sensor when the sensor looks square on to it; beyond the edge the beams miss.
TriangleMesh convexEdge(double turnDeg) {
  const double t = turnDeg * kPi / 180.0;
  const Eigen::Vector3d alongB(std::cos(t), 0, -std::sin(t));
  TriangleMesh m;
  m.vertices = {{0, -50, 0}, {0, 50, 0}, {-60, 50, 0}, {-60, -50, 0}};
  m.vertices.push_back(60.0 * alongB + Eigen::Vector3d(0, -50, 0));
  m.vertices.push_back(60.0 * alongB + Eigen::Vector3d(0, 50, 0));
  // Counter-clockwise seen from outside: face A from +z, face B from its outward normal.
  m.faces = {{0, 1, 2}, {0, 2, 3}, {0, 4, 5}, {0, 5, 1}};
  return m;
}

// The nearest distance from the edge at which a pose square on to face A reads, stepping its axis
// towards the edge by 0.05 mm, with the beam triangle turned so that beam 0 points from the axis
// along `beam0` (unit, in the face).
double nearestReading(Sensor& sensor, const Eigen::Vector3d& beam0) {
  const Eigen::Vector3d axis(0, 0, -1);
  const TangentFrame f = tangentFrame(axis);
  const double roll = std::atan2(beam0.dot(f.y), beam0.dot(f.x));
  double nearest = NAN;
  for (int k = 0; k < 160; ++k) {
    const double e = 8.0 - 0.05 * k;
    const std::optional<Measurement> m = sensor.measure({Eigen::Vector3d(-e, 3.0, 30.0), axis, roll});
    if (!m) break;
    EXPECT_NEAR(m->point.x(), -e, 1e-6);
    EXPECT_NEAR(m->normal.z(), 1.0, 1e-9);
    nearest = e;
  }
  return nearest;
}

TEST(TriLaserRoll, TurnedTriangleReadsNearerAConvexEdge) {
  TriLaserOptions o;
  o.noiseSigma = 0.0;
  BeamModelOptions beams;
  beams.noiseSigma = 0.0;
  for (const double turn : {120.0, 150.0}) {
    const TriangleMesh edge = convexEdge(turn);
    const EmbreeScene scene(edge);
    TriLaser tri(scene, o);
    PlaneFitSensor fit(scene, beams, triLaserPattern());
    for (Sensor* sensor : {static_cast<Sensor*>(&tri), static_cast<Sensor*>(&fit)}) {
      // Beam 0 away from the edge: beams 1 and 2 lie a/2 nearer the edge than the axis, side by side
      // along it, so the axis gets within a/2 of the edge; beam 0 towards it: within a only.
      const double pairNear = nearestReading(*sensor, Eigen::Vector3d(-1, 0, 0));
      const double oneNear = nearestReading(*sensor, Eigen::Vector3d(1, 0, 0));
      EXPECT_NEAR(pairNear, 0.5 * o.beamRadius, 0.051) << turn;
      EXPECT_NEAR(oneNear, o.beamRadius, 0.051) << turn;
    }
  }
}

TEST(TriLaserRoll, PlaneFitTriLaserTurnsAsTriLaserDoes) {
  // A 60-degree convex edge read from over it, along the bisector of its faces: the beams straddle it,
  // so the reading depends on how the triangle is turned; both tri-lasers read the same.
  const TriangleMesh edge = convexEdge(60.0);
  const EmbreeScene scene(edge);
  TriLaserOptions o;
  o.noiseSigma = 0.0;
  BeamModelOptions beams;
  beams.noiseSigma = 0.0;
  TriLaser tri(scene, o);
  PlaneFitSensor fit(scene, beams, triLaserPattern());
  const double half = 30.0 * kPi / 180.0;
  const Eigen::Vector3d axis(-std::sin(half), 0, -std::cos(half));  // minus the bisector of the normals
  std::optional<Measurement> first;
  for (const double roll : {0.0, 0.7, -2.1, 3.0}) {
    const SensorPose pose{Eigen::Vector3d(0, 3, 0) - 30.0 * axis, axis, roll};
    const auto a = tri.measure(pose), b = fit.measure(pose);
    ASSERT_TRUE(a && b) << roll;
    EXPECT_NEAR((a->point - b->point).norm(), 0.0, 1e-9) << roll;
    EXPECT_NEAR((a->normal - b->normal).norm(), 0.0, 1e-9) << roll;
    if (!first)
      first = a;
    else
      EXPECT_GT((a->normal - first->normal).norm(), 1e-3) << roll << ": the roll changed nothing";
  }
}

}  // namespace
}  // namespace csfa
