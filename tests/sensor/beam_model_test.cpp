// The faults of beam_model.h: each changes what it should and nothing else.
#include "csfa/sensor/beam_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "csfa/sensor/sensor_model.h"
#include "sensor/analytic_surfaces.h"

namespace csfa {
namespace {

const SensorPose kDown{Eigen::Vector3d(0, 0, 30), -Eigen::Vector3d::UnitZ()};

std::vector<std::optional<Measurement>> readMany(const RayCaster& caster, const SensorModelOptions& o,
                                                 const SensorPose& pose, int count) {
  const auto sensor = makeSensor(caster, o);
  std::vector<std::optional<Measurement>> out;
  for (int i = 0; i < count; ++i) out.push_back(sensor->measure(pose));
  return out;
}

SensorModelOptions noisy(const std::string& sensor) {
  SensorModelOptions o;
  o.spec = parseSensorSpec(sensor);
  o.beams.noiseSigma = 0.02;
  o.beams.seed = 11;
  return o;
}

bool same(const std::optional<Measurement>& a, const std::optional<Measurement>& b) {
  return a.has_value() == b.has_value() && (!a || (a->point == b->point && a->normal == b->normal));
}

// Binomial count of `trials` with probability p: within 5 standard deviations.
void expectBinomial(int count, int trials, double p) {
  const double sd = std::sqrt(trials * p * (1 - p));
  EXPECT_NEAR(count, trials * p, 5 * sd + 1) << "p " << p;
}

TEST(SensorFaults, DefaultIsOff) { EXPECT_FALSE(SensorFaults{}.any()); }

TEST(SensorFaults, DropoutOnlyRemovesReadings) {
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  for (const char* name : {"trilaser", "array:3", "point"}) {
    SensorModelOptions o = noisy(name);
    const auto plain = readMany(plane, o, kDown, 4000);
    o.beams.faults.dropout = 0.05;
    const auto faulty = readMany(plane, o, kDown, 4000);
    int dropped = 0;
    for (std::size_t i = 0; i < plain.size(); ++i) {
      ASSERT_TRUE(plain[i]);
      if (!faulty[i])
        ++dropped;
      else
        EXPECT_TRUE(same(plain[i], faulty[i])) << name << " " << i;
    }
    const int beams = o.spec.kind == SensorKind::Array ? 9 : 3;
    expectBinomial(dropped, 4000, 1 - std::pow(0.95, beams));
  }
}

TEST(SensorFaults, OutliersOnlyReplaceRangesWithinTheWindow) {
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  SensorModelOptions o = noisy("array:4");
  const auto plain = readMany(plane, o, kDown, 4000);
  o.beams.faults.outliers = 0.02;
  const auto faulty = readMany(plane, o, kDown, 4000);
  int changed = 0;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    ASSERT_TRUE(plain[i] && faulty[i]);  // an outlier stays in the window: never "no data"
    if (same(plain[i], faulty[i])) continue;
    ++changed;
    // One wrong beam of 16 moves the plane by at most its range error (<= 5 mm) over the axis.
    EXPECT_LT(std::abs(faulty[i]->point.z()), 5.0);
  }
  expectBinomial(changed, 4000, 1 - std::pow(0.98, 16));
}

TEST(SensorFaults, MisalignmentTiltsEveryBeamByTheAngle) {
  // Plane perpendicular to the axis: a beam tilted by a reads 30 / cos a instead of 30, whatever its
  // direction; with the same noise draws, the reading moves along the axis by exactly that amount.
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  for (const char* name : {"trilaser", "array:3", "line:5", "point"}) {
    SensorModelOptions o = noisy(name);
    const auto plain = readMany(plane, o, kDown, 50);
    o.beams.faults.misalignDeg = 2.0;
    const auto tilted = readMany(plane, o, kDown, 50);
    const double shift = 30.0 / std::cos(2.0 * std::numbers::pi / 180.0) - 30.0;  // 0.0183 mm
    for (std::size_t i = 0; i < plain.size(); ++i) {
      ASSERT_TRUE(plain[i] && tilted[i]);
      EXPECT_NEAR(plain[i]->point.z() - tilted[i]->point.z(), shift, 1e-9) << name;
      EXPECT_NEAR(testing::angleDeg(plain[i]->normal, tilted[i]->normal), 0.0, 1e-6) << name;
    }
  }
}

TEST(SensorFaults, MisalignmentOnATiltedPlaneDependsOnTheSeededDirections) {
  // On a 30-degree plane the tilted beams' lateral shift (30 tan 1 deg = 0.52 mm) changes their ranges
  // by up to 0.3 mm: the normal moves, by an amount fixed by the seed.
  const Eigen::Vector3d n(0, -std::sin(std::numbers::pi / 6), std::cos(std::numbers::pi / 6));
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), n);
  SensorModelOptions o;
  o.beams.noiseSigma = 0.0;
  o.beams.faults.misalignDeg = 1.0;
  auto reading = [&](std::uint64_t seed) {
    o.beams.seed = seed;
    return *makeSensor(plane, o)->measure(kDown);
  };
  const Measurement a = reading(1), b = reading(1), c = reading(2);
  EXPECT_EQ(a.normal, b.normal);
  EXPECT_GT(testing::angleDeg(a.normal, n), 0.05);
  EXPECT_LT(testing::angleDeg(a.normal, n), 3.0);
  EXPECT_GT(testing::angleDeg(a.normal, c.normal), 1e-3);
}

TEST(SensorFaults, MaxIncidenceSilencesSteepBeamsOnly) {
  const double tilt = 20.0 * std::numbers::pi / 180.0;
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(),
                                     Eigen::Vector3d(0, -std::sin(tilt), std::cos(tilt)));
  for (const char* name : {"trilaser", "array:4", "line:6", "point"}) {
    SensorModelOptions o = noisy(name);
    const auto plain = readMany(plane, o, kDown, 20);
    o.beams.faults.maxIncidenceDeg = 25.0;
    const auto loose = readMany(plane, o, kDown, 20);
    o.beams.faults.maxIncidenceDeg = 15.0;
    const auto strict = readMany(plane, o, kDown, 20);
    for (std::size_t i = 0; i < plain.size(); ++i) {
      ASSERT_TRUE(plain[i]) << name;
      EXPECT_TRUE(same(plain[i], loose[i])) << name;
      EXPECT_FALSE(strict[i]) << name;
    }
  }
}

TEST(SensorFaults, LargeNoiseStaysGaussian) {
  // The paper's hardware: 0.81 mm on a plane. The N x N array averages N^2 ranges at the axis.
  const testing::AnalyticPlane plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  SensorModelOptions o;
  o.spec = parseSensorSpec("array:3");
  o.beams.noiseSigma = 0.81;
  o.beams.seed = 3;
  double sumSq = 0.0;
  int n = 0;
  for (const auto& m : readMany(plane, o, kDown, 4000))
    if (m) {
      sumSq += m->point.z() * m->point.z();
      ++n;
    }
  EXPECT_GT(n, 3900);  // 5 sigma = 4 mm of the 5 mm half-window: a few readings fall outside
  EXPECT_NEAR(std::sqrt(sumSq / n), 0.81 / 3.0, 0.02);
}

}  // namespace
}  // namespace csfa
