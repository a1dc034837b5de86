// sampleSurface: determinism, points on the surface, and uniformity by area (statistical checks at
// fixed seeds, with tolerances of three standard deviations).
#include "csfa/mesh/sample.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>

#include "csfa/error.h"

namespace csfa {
namespace {

TriangleMesh unitSquare() {
  return {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{{0, 1, 2}}, {{0, 2, 3}}}};
}

// Two disjoint triangles of areas 1 and 3, the second one tilted.
TriangleMesh areasOneAndThree() {
  return {{{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {2, 0, 0}, {5, 0, 0}, {2, 0, 2}}, {{{0, 1, 2}}, {{3, 4, 5}}}};
}

TEST(SampleSurface, SameSeedGivesIdenticalSamples) {
  const TriangleMesh mesh = areasOneAndThree();
  const SurfaceSamples a = sampleSurface(mesh, {.count = 1000, .seed = 42});
  const SurfaceSamples b = sampleSurface(mesh, {.count = 1000, .seed = 42});
  ASSERT_EQ(a.points.size(), 1000u);
  ASSERT_EQ(a.normals.size(), 1000u);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.normals, b.normals);
  const SurfaceSamples c = sampleSurface(mesh, {.count = 1000, .seed = 43});
  EXPECT_NE(a.points, c.points);
}

TEST(SampleSurface, WithoutNormalsGivesTheSamePoints) {
  const TriangleMesh mesh = areasOneAndThree();
  const SurfaceSamples a = sampleSurface(mesh, {.count = 500, .seed = 7});
  const SurfaceSamples b = sampleSurface(mesh, {.count = 500, .seed = 7, .normals = false});
  EXPECT_EQ(a.points, b.points);
  EXPECT_TRUE(b.normals.empty());
}

TEST(SampleSurface, FirstSamplesAreFixedAcrossPlatforms) {
  // mt19937_64's sequence is fixed by the C++ standard and the mapping to doubles is csfa's own, so
  // these values must not change with the compiler or standard library.
  // (The tolerance only allows for compilers that fuse multiply-adds.)
  const SurfaceSamples s = sampleSurface(unitSquare(), {.count = 2, .seed = 1});
  EXPECT_NEAR(s.points[0].x(), 0.36933323214435665, 1e-15);
  EXPECT_NEAR(s.points[0].y(), 0.16664865882860835, 1e-15);
  EXPECT_NEAR(s.points[1].x(), 0.5923665366839348, 1e-15);
  EXPECT_NEAR(s.points[1].y(), 0.53985801052017535, 1e-15);
}

TEST(SampleSurface, CountBelowOneIsAParameterError) {
  EXPECT_THROW(sampleSurface(unitSquare(), {.count = 0}), ParameterError);
}

TEST(SampleSurface, MeshWithoutAreaIsRejected) {
  EXPECT_THROW(sampleSurface(TriangleMesh{}, {.count = 10}), InputError);
  const TriangleMesh line{{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{{0, 1, 2}}}};
  EXPECT_THROW(sampleSurface(line, {.count = 10}), InputError);
}

TEST(SampleSurface, SamplesLieOnTheirFacesWithFaceNormals) {
  const TriangleMesh mesh = areasOneAndThree();
  const SurfaceSamples s = sampleSurface(mesh, {.count = 2000, .seed = 5});
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const ClosestPoint c = closestPoint(mesh, s.points[i]);
    ASSERT_LT(c.distance, 1e-12) << s.points[i].transpose();
    EXPECT_EQ(s.normals[i], faceNormal(mesh, c.face));
  }
}

TEST(SampleSurface, ZeroAreaFacesAreNeverChosen) {
  TriangleMesh mesh = unitSquare();
  mesh.vertices.emplace_back(3, 0, 0);
  mesh.faces.push_back({1, 4, 4});  // zero area, between two good faces in the list
  mesh.faces.push_back({0, 1, 2});
  const SurfaceSamples s = sampleSurface(mesh, {.count = 5000, .seed = 9});
  for (const auto& n : s.normals) ASSERT_EQ(n, Eigen::Vector3d::UnitZ());
}

TEST(SampleSurface, FacesAreChosenInProportionToArea) {
  constexpr std::size_t kCount = 100000;
  const SurfaceSamples s = sampleSurface(areasOneAndThree(), {.count = kCount, .seed = 3});
  std::size_t inSmall = 0;
  for (const auto& p : s.points) inSmall += p.x() < 1.5 ? 1 : 0;
  const double p = 0.25, sigma = std::sqrt(p * (1 - p) / kCount);
  EXPECT_NEAR(double(inSmall) / kCount, p, 3 * sigma);
}

TEST(SampleSurface, UnitSquareSamplesAreUniform) {
  constexpr std::size_t kCount = 100000;
  const SurfaceSamples s = sampleSurface(unitSquare(), {.count = kCount, .seed = 11});
  // Mean of a uniform variable on [0, 1] is 1/2 with variance 1/12.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : s.points) mean += p;
  mean /= kCount;
  const double sigma = std::sqrt(1.0 / 12.0 / kCount);
  EXPECT_NEAR(mean.x(), 0.5, 3 * sigma);
  EXPECT_NEAR(mean.y(), 0.5, 3 * sigma);
  EXPECT_EQ(mean.z(), 0.0);
  // Chi-square over a 5 x 5 grid of cells that straddle the diagonal; 24 degrees of freedom, the
  // 99.9 % quantile is 51.2.
  std::array<std::size_t, 25> cells{};
  for (const auto& p : s.points) {
    ASSERT_TRUE(p.x() >= 0 && p.x() <= 1 && p.y() >= 0 && p.y() <= 1) << p.transpose();
    const int i = std::min(4, int(p.x() * 5)), j = std::min(4, int(p.y() * 5));
    ++cells[j * 5 + i];
  }
  const double expected = double(kCount) / cells.size();
  double chi2 = 0;
  for (const std::size_t c : cells) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, 51.2);
}

}  // namespace
}  // namespace csfa
