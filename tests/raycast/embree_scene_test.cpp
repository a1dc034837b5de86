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
    const Ray ray{Eigen::Vector3d(u(rng), u(rng), u(rng)),
                  Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized()};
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

// intersect3 traces a 4-wide packet; it must report what three single-ray queries report, for
// tri-laser-like parallel triples and for unrelated rays (hits, misses and tMax cut-offs mixed).
TEST(EmbreeScene, PacketIntersect3MatchesSingleRays) {
  const TriangleMesh mesh = octahedron(50.0);
  const EmbreeScene scene(mesh);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-80.0, 80.0), t(5.0, 120.0);
  int hits = 0, misses = 0;
  for (int i = 0; i < 4000; ++i) {
    Ray rays[3];
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    for (int k = 0; k < 3; ++k) {
      const bool parallel = i % 2 == 0;
      const Eigen::Vector3d dir = parallel ? d : Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      const Eigen::Vector3d o = parallel && k > 0
                                    ? rays[0].origin + Eigen::Vector3d(g(rng), g(rng), g(rng)) * 5.0
                                    : Eigen::Vector3d(u(rng), u(rng), u(rng));
      rays[k] = Ray{o, dir, i % 3 == 0 ? t(rng) : 1e30};
    }
    std::optional<RayHit> packet[3];
    scene.intersect3(rays, packet);
    for (int k = 0; k < 3; ++k) {
      const auto single = scene.intersect(rays[k]);
      ASSERT_EQ(packet[k].has_value(), single.has_value()) << i << " beam " << k;
      if (!single) {
        ++misses;
        continue;
      }
      ++hits;
      EXPECT_EQ(packet[k]->face, single->face);
      EXPECT_NEAR(packet[k]->distance, single->distance, 1e-4);
      EXPECT_EQ(packet[k]->normal, single->normal);
    }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 1000);
}

TEST(EmbreeScene, EmptyMeshIsAnInputError) { EXPECT_THROW(EmbreeScene(TriangleMesh{}), InputError); }

}  // namespace
}  // namespace csfa
