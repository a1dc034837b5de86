#include "csfa/metrics/coverage.h"

#include <gtest/gtest.h>

#include <random>

#include "csfa/mesh/sample.h"
#include "csfa/meshes/test_pieces.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - a - t * ab).norm();
}

TEST(Coverage, AgreesWithABruteForceComputation) {
  const TriangleMesh mesh = meshes::plateWithVoids();
  // A cloud with holes in it: a jittered lattice with a missing band.
  std::vector<Eigen::Vector3d> cloud;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> jitter(-0.8, 0.8);
  for (double x = -150; x <= 150; x += 3)
    for (double y = -100; y <= 100; y += 3)
      if (!(x > 20 && x < 40)) cloud.emplace_back(x + jitter(rng), y + jitter(rng), 0.0);

  const CoverageOptions o{3.0, 5.0, 5000, 4};
  const CoverageReport r = evaluateCoverage(mesh, cloud, o);

  const SurfaceSamples truth = sampleSurface(mesh, {5000, 4});
  const auto edges = boundaryEdges(mesh);
  std::size_t inner = 0, coveredInner = 0, covered = 0, rasterInner = 0;
  double gap = 0.0;
  for (const auto& s : truth.points) {
    double nearest = 1e30, rim = 1e30;
    for (const auto& c : cloud) nearest = std::min(nearest, (c - s).norm());
    for (const auto& e : edges)
      rim = std::min(rim, segmentDistance(s, mesh.vertices[e[0]], mesh.vertices[e[1]]));
    covered += nearest <= 3.0;
    if (rim < 5.0) continue;
    ++inner;
    coveredInner += nearest <= 3.0;
    rasterInner += nearest <= 3.0 / std::sqrt(2.0);
    gap = std::max(gap, nearest);
  }
  EXPECT_EQ(r.samples, 5000u);
  EXPECT_EQ(r.effectiveSamples(), inner);
  EXPECT_DOUBLE_EQ(r.coverage, double(coveredInner) / double(inner));
  EXPECT_DOUBLE_EQ(r.rawCoverage, double(covered) / 5000.0);
  EXPECT_DOUBLE_EQ(r.rasterCoverage, double(rasterInner) / double(inner));
  EXPECT_LT(r.rasterCoverage, r.coverage);
  EXPECT_NEAR(r.largestGap, gap, 1e-9);
  EXPECT_LT(r.coverage, 0.97);  // the missing band shows
  EXPECT_GT(r.largestGap, 8.0);
  EXPECT_NEAR(r.overSampling, cloud.size() * 9.0 / surfaceArea(mesh), 1e-12);
}

TEST(Coverage, SharedGroundTruthGivesTheSameReport) {
  const TriangleMesh mesh = meshes::plateWithCutout();
  const CoverageOptions o{4.0, 5.0, 0, 2};
  const GroundTruth truth = makeGroundTruth(mesh, o);
  std::vector<Eigen::Vector3d> cloud;
  for (double x = -150; x <= 150; x += 4)
    for (double y = -150; y <= 150; y += 4) cloud.emplace_back(x, y, 0.0);
  const CoverageReport a = evaluateCoverage(truth, cloud), b = evaluateCoverage(mesh, cloud, o);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.rimSamples, b.rimSamples);
  EXPECT_EQ(a.coverage, b.coverage);
  EXPECT_EQ(a.rasterCoverage, b.rasterCoverage);
  EXPECT_EQ(a.largestGap, b.largestGap);
  // A square lattice of pitch d covers every point within d / sqrt(2): raster coverage is complete.
  EXPECT_EQ(a.rasterCoverage, 1.0);
}

TEST(Coverage, ClosedMeshHasNoRim) {
  const TriangleMesh sphere = meshes::sphere(50.0);
  const std::vector<Eigen::Vector3d> nothing;
  const CoverageReport r = evaluateCoverage(sphere, nothing, {3.0, 5.0, 1000, 1});
  EXPECT_EQ(r.rimSamples, 0u);
  EXPECT_EQ(r.coverage, 0.0);
}

TEST(Coverage, DistanceToBoundaryIsExact) {
  const TriangleMesh plate = testing::gridPlane(10.0, 4);
  const std::vector<Eigen::Vector3d> q = {{0, 0, 0}, {9, 0, 0}, {9, 9, 0}, {0, 0, 3}};
  const auto d = distancesToBoundary(plate, q, 20.0);
  EXPECT_NEAR(d[0], 10.0, 1e-12);
  EXPECT_NEAR(d[1], 1.0, 1e-12);
  EXPECT_NEAR(d[2], 1.0, 1e-12);
  EXPECT_NEAR(d[3], std::sqrt(100.0 + 9.0), 1e-12);
}

}  // namespace
}  // namespace csfa
