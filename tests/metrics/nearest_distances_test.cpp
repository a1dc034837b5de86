#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "csfa/meshes/test_pieces.h"
#include "csfa/metrics/coverage.h"

namespace csfa {
namespace {

// The k-d tree answers the exact nearest distance (brute force in double), whatever the thread count.
TEST(NearestDistances, EqualsBruteForceExactlyAndIsThreadCountIndependent) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-500.0, 500.0);
  std::vector<Eigen::Vector3d> points, queries;
  for (int i = 0; i < 3000; ++i) points.emplace_back(u(rng), u(rng), 0.01 * u(rng));
  for (int i = 0; i < 20000; ++i) queries.emplace_back(u(rng), u(rng), 0.01 * u(rng));
  for (int i = 0; i < 200; ++i) queries.push_back(points[i]);  // zero distances
  const auto parallel = nearestDistances(points, queries);
  std::vector<double> serial;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = nearestDistances(points, queries);
  }
  ASSERT_EQ(parallel.size(), queries.size());
  EXPECT_TRUE(parallel == serial);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    double best = 1e300;
    for (const auto& p : points) best = std::min(best, (p - queries[i]).squaredNorm());
    ASSERT_EQ(parallel[i], std::sqrt(best)) << i;
  }
}

// Each point's nearest other point: brute force in double, 0 for a duplicate, +inf alone.
TEST(NearestNeighbourDistances, EqualsBruteForceOverTheOtherPoints) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 2000; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  points.push_back(points[7]);
  const auto d = nearestNeighbourDistances(points);
  ASSERT_EQ(d.size(), points.size());
  EXPECT_EQ(d[7], 0.0);
  EXPECT_EQ(d.back(), 0.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    double best = 1e300;
    for (std::size_t j = 0; j < points.size(); ++j)
      if (j != i) best = std::min(best, (points[j] - points[i]).squaredNorm());
    ASSERT_EQ(d[i], std::sqrt(best)) << i;
  }
  EXPECT_TRUE(std::isinf(nearestNeighbourDistances({Eigen::Vector3d::Zero()})[0]));
  EXPECT_TRUE(nearestNeighbourDistances({}).empty());
}

TEST(DistancesToBoundary, ThreadCountIndependent) {
  const TriangleMesh plate = meshes::flatPlate(100, 80, 5);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-60.0, 60.0);
  std::vector<Eigen::Vector3d> q;
  for (int i = 0; i < 20000; ++i) q.emplace_back(u(rng), u(rng), 0.0);
  const auto parallel = distancesToBoundary(plate, q, 6.0);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  EXPECT_TRUE(parallel == distancesToBoundary(plate, q, 6.0));
}

}  // namespace
}  // namespace csfa
