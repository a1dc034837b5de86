#include "csfa/sensor/sensor_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/raycast/embree_scene.h"
#include "csfa/sensor/tri_laser.h"

namespace csfa {
namespace {

// Poses near a sphere of radius 150 about the origin, axis near the inward normal, at 24-36 mm: most
// see the surface, some read out of range.
std::vector<SensorPose> posesAroundSphere(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<SensorPose> out;
  for (int i = 0; i < count; ++i) {
    Eigen::Vector3d n(g(rng), g(rng), g(rng));
    n.normalize();
    const Eigen::Vector3d axis = (-n + 0.2 * Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
    out.push_back({150.0 * n + (30.0 + 6.0 * u(rng)) * n, axis});
  }
  return out;
}

TEST(SensorModel, ParsesEveryNameAndPrintsItBack) {
  for (const std::string name : {"trilaser", "array:2", "array:16", "line:2", "line:64", "point"})
    EXPECT_EQ(toString(parseSensorSpec(name)), name);
  EXPECT_EQ(parseSensorSpec("array:5").kind, SensorKind::Array);
  EXPECT_EQ(parseSensorSpec("array:5").beams, 5);
  EXPECT_EQ(parseSensorSpec("line:7").kind, SensorKind::Line);
  EXPECT_EQ(parseSensorSpec("point").kind, SensorKind::Point);
  EXPECT_EQ(parseSensorSpec("trilaser").kind, SensorKind::TriLaser);
}

TEST(SensorModel, RejectsMalformedNamesNamingTheFlag) {
  for (const std::string bad : {"", "tri", "array", "array:", "array:1", "array:x", "array:4x", "array:-3",
                                "array:101", "line:1", "line:", "point:3", "trilaser:3", "Array:4"}) {
    try {
      parseSensorSpec(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const ParameterError& e) {
      EXPECT_NE(std::string(e.what()).find("--sensor"), std::string::npos) << e.what();
    }
  }
}

// Every absurd value of every field: ParameterError whose message names the field.
TEST(SensorModel, RejectsAbsurdValuesNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    std::string flag;
    std::function<void(SensorModelOptions&)> set;
  };
  std::vector<Case> cases;
  for (double v : {-1.0, 90.0, 120.0, nan})
    cases.push_back({"misalign", [v](auto& o) { o.beams.faults.misalignDeg = v; }});
  for (double v : {-0.1, 1.5, nan})
    cases.push_back({"dropout", [v](auto& o) { o.beams.faults.dropout = v; }});
  for (double v : {-0.1, 1.01, nan})
    cases.push_back({"outliers", [v](auto& o) { o.beams.faults.outliers = v; }});
  for (double v : {0.0, -5.0, 90.5, nan})
    cases.push_back({"max_incidence", [v](auto& o) { o.beams.faults.maxIncidenceDeg = v; }});
  for (double v : {-0.01, 2.5, nan}) cases.push_back({"noise", [v](auto& o) { o.beams.noiseSigma = v; }});
  for (double v : {0.0, -1.0, 101.0, nan})
    cases.push_back({"beam_radius", [v](auto& o) { o.beams.beamRadius = v; }});
  cases.push_back({"--sensor", [](auto& o) { o.spec = SensorSpec{SensorKind::Array, 1}; }});
  cases.push_back({"--sensor", [](auto& o) { o.spec = SensorSpec{SensorKind::TriLaser, 3}; }});
  for (double v : {-1.0, 95.0, nan})
    cases.push_back({"normal deviation", [v](auto& o) {
                       o.robust = true;
                       o.robustOptions.maxNormalDeviationDeg = v;
                     }});
  cases.push_back({"residual", [](auto& o) {
                     o.robust = true;
                     o.robustOptions.maxResidual = -1.0;
                   }});
  const TriangleMesh mesh = meshes::flatPlate(100, 100, 10);
  const EmbreeScene scene(mesh);
  for (const Case& c : cases) {
    SensorModelOptions o;
    c.set(o);
    try {
      makeSensor(scene, o);
      ADD_FAILURE() << c.flag << " accepted";
    } catch (const ParameterError& e) {
      EXPECT_NE(std::string(e.what()).find(c.flag), std::string::npos) << e.what();
    }
  }
}

TEST(SensorModel, AcceptsTheEdgesOfEveryRange) {
  SensorModelOptions o;
  o.beams.faults = SensorFaults{89.0, 1.0, 1.0, 90.0};
  o.beams.noiseSigma = 0.81;  // the paper's hardware on a plane
  o.robust = true;
  EXPECT_NO_THROW(validate(o));
  o.beams.faults = SensorFaults{0.0, 0.0, 0.0, 0.5};
  EXPECT_NO_THROW(validate(o));
}

// With faults and robust measurement off the factory's tri-laser is today's TriLaser, bit for bit,
// noise included, over poses that see the surface, miss it, and read out of range.
TEST(SensorModel, TrilaserWithoutFaultsReadsExactlyWhatTriLaserReads) {
  const TriangleMesh mesh = meshes::sphere(150);
  const EmbreeScene scene(mesh);
  for (double sigma : {0.0, 0.01, 0.5}) {
    TriLaserOptions t;
    t.noiseSigma = sigma;
    t.seed = 99;
    TriLaser reference(scene, t);
    SensorModelOptions o;
    o.beams.noiseSigma = sigma;
    o.beams.seed = 99;
    const auto sensor = makeSensor(scene, o);
    int seen = 0, empty = 0;
    for (const SensorPose& pose : posesAroundSphere(3000, 5)) {
      const auto a = reference.measure(pose), b = sensor->measure(pose);
      ASSERT_EQ(a.has_value(), b.has_value());
      if (!a) {
        ++empty;
        continue;
      }
      ++seen;
      EXPECT_EQ(a->point, b->point);
      EXPECT_EQ(a->normal, b->normal);
    }
    EXPECT_GT(seen, 1000);
    EXPECT_GT(empty, 10);
    EXPECT_TRUE(sensor->lastVisitedPoses().empty());
    EXPECT_EQ(sensor->rejectedReadings(), 0u);
  }
}

// Automatic robust thresholds: the normal check widens with the noise so that noise alone seldom fails
// it (4 sigma of the normal per axis), never below 10 degrees; explicit values are kept.
TEST(SensorModel, RobustThresholdsFollowTheNoise) {
  SensorModelOptions o;
  o.robust = true;
  o.beams.noiseSigma = 0.01;
  EXPECT_DOUBLE_EQ(robustThresholds(o).maxNormalDeviationDeg, 10.0);
  EXPECT_DOUBLE_EQ(robustThresholds(o).maxResidual, 0.14);
  o.beams.noiseSigma = 0.81;
  const double tri = 0.81 / (5.0 * std::sqrt(1.5)) * 180.0 / std::numbers::pi;  // 7.58 degrees
  EXPECT_NEAR(normalNoiseDeg(o), tri, 1e-9);
  EXPECT_NEAR(robustThresholds(o).maxNormalDeviationDeg, 4 * tri, 1e-9);
  o.spec = parseSensorSpec("array:4");  // sum of x^2 over the grid: 16 r^2 5 / 9
  EXPECT_NEAR(normalNoiseDeg(o), 0.81 / (5.0 * std::sqrt(80.0 / 9.0)) * 180.0 / std::numbers::pi, 1e-9);
  o.robustOptions.maxNormalDeviationDeg = 5.0;
  o.robustOptions.maxResidual = 0.3;
  EXPECT_EQ(robustThresholds(o).maxNormalDeviationDeg, 5.0);
  EXPECT_EQ(robustThresholds(o).maxResidual, 0.3);
}

// The stated normal noise is what the sensor shows: per-axis spread on a plane seen square on.
TEST(SensorModel, NormalNoiseIsWhatTheSensorsShow) {
  const TriangleMesh mesh = meshes::flatPlate(200, 200, 10);
  const EmbreeScene scene(mesh);
  for (const std::string name : {"trilaser", "array:3", "point"}) {
    SensorModelOptions o;
    o.spec = parseSensorSpec(name);
    o.beams.noiseSigma = 0.05;
    const auto s = makeSensor(scene, o);
    double sum = 0.0;
    const int count = 4000;
    for (int i = 0; i < count; ++i) {
      const auto m = s->measure({Eigen::Vector3d(1, 2, 30), -Eigen::Vector3d::UnitZ()});
      ASSERT_TRUE(m);
      sum += m->normal.x() * m->normal.x() + m->normal.y() * m->normal.y();
    }
    const double perAxisDeg = std::sqrt(sum / (2 * count)) * 180.0 / std::numbers::pi;
    EXPECT_NEAR(perAxisDeg, normalNoiseDeg(o), 0.05 * normalNoiseDeg(o)) << name;
  }
}

TEST(SensorModel, DescribesEverySensorWithItsNumbers) {
  BeamModelOptions b;
  b.beamRadius = 4.5;
  for (SensorKind k : {SensorKind::TriLaser, SensorKind::Array, SensorKind::Line, SensorKind::Point}) {
    const std::string text = describe(k, b);
    EXPECT_NE(text.find("4.5 mm"), std::string::npos) << text;
    EXPECT_NE(text.find("25-35 mm"), std::string::npos) << text;
    EXPECT_NE(text.find("Normal"), std::string::npos) << text;
  }
}

}  // namespace
}  // namespace csfa
