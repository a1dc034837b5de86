#include "csfa/raycast/embree_scene.h"

#include <gtest/gtest.h>

#include <random>

#include "csfa/error.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

// A closed octahedron: every ray from inside hits exactly one face.
TriangleMesh octahedron(double r) {
  TriangleMesh m;
  m.vertices = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  m.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

TEST(EmbreeScene, AgreesWithBruteForceOnRandomRays) {
  const TriangleMesh mesh = octahedron(50.0);
  const EmbreeScene embree(mesh);
  const BruteForceRayCaster brute(mesh);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-80.0, 80.0);
  int hits = 0;
  for (int i = 0; i < 5000; ++i) {
    const Ray ray{Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized()};
    const auto a = embree.intersect(ray), b = brute.intersect(ray);
    ASSERT_EQ(a.has_value(), b.has_value()) << i;
    if (!a) continue;
    ++hits;
    EXPECT_NEAR(a->distance, b->distance, 1e-3);  // Embree works in float32: ~1e-6 relative at 140 mm
    EXPECT_EQ(a->face, b->face);
    EXPECT_NEAR((a->normal - b->normal).norm(), 0.0, 1e-12);
  }
  EXPECT_GT(hits, 300);
}

TEST(EmbreeScene, Intersect3MatchesSingleRays) {
  const TriangleMesh mesh = testing::gridPlane(20.0, 8);
  const EmbreeScene scene(mesh);
  const Ray rays[3] = {{Eigen::Vector3d(0, 0, 10), -Eigen::Vector3d::UnitZ()},
                       {Eigen::Vector3d(30, 0, 10), -Eigen::Vector3d::UnitZ()},
                       {Eigen::Vector3d(5, 5, 10), -Eigen::Vector3d::UnitZ(), 5.0}};
  std::optional<RayHit> hits[3];
  scene.intersect3(rays, hits);
  ASSERT_TRUE(hits[0]);
  EXPECT_NEAR(hits[0]->distance, 10.0, 1e-5);
  EXPECT_FALSE(hits[1]);  // off the plane
  EXPECT_FALSE(hits[2]);  // beyond tMax
}

TEST(EmbreeScene, EmptyMeshIsAnInputError) {
  EXPECT_THROW(EmbreeScene(TriangleMesh{}), InputError);
}

}  // namespace
}  // namespace csfa
