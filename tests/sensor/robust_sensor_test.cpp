#include "csfa/sensor/robust_sensor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "csfa/error.h"
#include "csfa/sensor/sensor_model.h"
#include "sensor/analytic_surfaces.h"

namespace csfa {
namespace {

const SensorPose kDown{Eigen::Vector3d(0, 0, 30), -Eigen::Vector3d::UnitZ()};

SensorModelOptions model(const std::string& name, bool robust) {
  SensorModelOptions o;
  o.spec = parseSensorSpec(name);
  o.beams.noiseSigma = 0.02;
  o.beams.seed = 21;
  o.robust = robust;
  return o;
}

TEST(RobustSensor, PassesConsistentReadingsThroughUnchanged) {
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  for (const char* name : {"trilaser", "array:4", "line:8", "point"}) {
    const auto plain = makeSensor(plane, model(name, false));
    const auto robust = makeSensor(plane, model(name, true));
    for (int i = 0; i < 200; ++i) {
      const auto a = plain->measure(kDown), b = robust->measure(kDown);
      ASSERT_TRUE(a && b);
      EXPECT_EQ(a->point, b->point);
      EXPECT_EQ(a->normal, b->normal);
      EXPECT_EQ(plain->lastVisitedPoses().size(), robust->lastVisitedPoses().size());
    }
    EXPECT_EQ(robust->rejectedReadings(), 0u) << name;
    EXPECT_EQ(robust->remeasuredReadings(), 0u) << name;
  }
}

TEST(RobustSensor, ReadingThatDisagreesWithItsParentIsReadAgainThenDiscarded) {
  // A 20-degree plane seen straight down: every reading deviates 20 degrees from -axis.
  const double t = 20.0 * std::numbers::pi / 180.0;
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, -std::sin(t), std::cos(t)));
  const auto s = makeSensor(plane, model("trilaser", true));
  for (int i = 0; i < 5; ++i) {
    EXPECT_FALSE(s->measure(kDown));
    ASSERT_EQ(s->lastVisitedPoses().size(), 2u);
    EXPECT_EQ(s->lastVisitedPoses()[1].origin, kDown.origin);
  }
  EXPECT_EQ(s->rejectedReadings(), 5u);
  EXPECT_EQ(s->remeasuredReadings(), 5u);
  // Seen along its normal it is accepted at once.
  const Eigen::Vector3d n(0, -std::sin(t), std::cos(t));
  EXPECT_TRUE(s->measure({30.0 * n, -n}));
  EXPECT_EQ(s->rejectedReadings(), 5u);
}

TEST(RobustSensor, NoDataIsReadAgainOnceUnlessSwitchedOff) {
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  SensorModelOptions o = model("point", true);
  const SensorPose tooFar{Eigen::Vector3d(0, 0, 40), kDown.axis};
  auto s = makeSensor(plane, o);
  EXPECT_FALSE(s->measure(tooFar));
  EXPECT_EQ(s->lastVisitedPoses().size(), 6u);  // the point sensor's three positions, twice
  EXPECT_EQ(s->remeasuredReadings(), 1u);
  EXPECT_EQ(s->rejectedReadings(), 0u);  // nothing seen, nothing rejected
  EXPECT_EQ(dynamic_cast<RobustSensor&>(*s).noDataRereads(), 1u);
  o.robustOptions.remeasureNoData = false;
  s = makeSensor(plane, o);
  EXPECT_FALSE(s->measure(tooFar));
  EXPECT_EQ(s->lastVisitedPoses().size(), 3u);
  EXPECT_EQ(s->remeasuredReadings(), 0u);
}

// Outliers in an array: the plane residual catches the large ones; what is accepted has a residual
// under the bound, and the re-read recovers most probes.
TEST(RobustSensor, ArrayResidualCatchesOutliers) {
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  SensorModelOptions o = model("array:4", true);
  o.beams.faults.outliers = 0.02;
  const auto s = makeSensor(plane, o);
  o.robust = false;
  const auto raw = makeSensor(plane, o);
  int accepted = 0;
  double worstRobust = 0.0, worstRaw = 0.0;
  for (int i = 0; i < 3000; ++i) {
    if (const auto m = s->measure(kDown)) {
      ++accepted;
      EXPECT_LE(s->lastResidual(), 0.1 + 4 * 0.02);
      worstRobust = std::max(worstRobust, testing::angleDeg(m->normal, Eigen::Vector3d::UnitZ()));
    }
    if (const auto m = raw->measure(kDown))
      worstRaw = std::max(worstRaw, testing::angleDeg(m->normal, Eigen::Vector3d::UnitZ()));
  }
  // 1 - 0.98^16 = 28 % of readings hold an outlier, and those it flags (a fraction q of all readings)
  // are re-read; the re-read is flagged with the same probability, so q^2 of the probes are rejected.
  const double q = s->remeasuredReadings() / 3000.0;
  EXPECT_GT(q, 0.1);
  EXPECT_LT(q, 0.28 + 0.03);
  EXPECT_EQ(static_cast<std::size_t>(3000 - accepted), s->rejectedReadings());
  EXPECT_NEAR(s->rejectedReadings(), 3000 * q * q, 5 * std::sqrt(3000 * q * q) + 1);
  EXPECT_GT(worstRaw, 5.0);
  EXPECT_LT(worstRobust, 2.0);
}

TEST(RobustSensor, IsDeterministic) {
  const testing::AnalyticSphere sphere(Eigen::Vector3d::Zero(), 150.0);
  SensorModelOptions o = model("trilaser", true);
  o.beams.faults = SensorFaults{1.0, 0.05, 0.05, 90.0};
  const auto a = makeSensor(sphere, o), b = makeSensor(sphere, o);
  const SensorPose pose{Eigen::Vector3d(0, 0, 180), -Eigen::Vector3d::UnitZ()};
  for (int i = 0; i < 500; ++i) {
    const auto x = a->measure(pose), y = b->measure(pose);
    ASSERT_EQ(x.has_value(), y.has_value());
    if (x) {
      EXPECT_EQ(x->point, y->point);
    }
  }
  EXPECT_EQ(a->rejectedReadings(), b->rejectedReadings());
  EXPECT_GT(a->remeasuredReadings(), 0u);
}

TEST(RobustSensor, NeedsASensorAndSaneOptions) {
  EXPECT_THROW(RobustSensor(nullptr), ParameterError);
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  RobustOptions r;
  r.maxResidual = 0.0;
  EXPECT_THROW(RobustSensor(makeSensor(plane, SensorModelOptions{}), r), ParameterError);
}

}  // namespace
}  // namespace csfa
