#include "csfa/raycast/embree_scene.h"

#include <gtest/gtest.h>

#include <random>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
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

// Tri-laser rays as the speculative casts make them: the beams of up to five sensor poses that share
// one axis, a step apart, over a curved piece and a plate (hits, misses past the rim and tMax cut-offs),
// plus packets of unrelated rays of every length 1..40. intersectMany must report what intersect()
// does, bit for bit: the tri-laser's readings must not depend on which way a hit was cast.
void expectPacketsEqualSingleRays(const TriangleMesh& mesh, const Eigen::Vector3d& centre, double spread,
                                  std::uint64_t seed) {
  const EmbreeScene scene(mesh);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> count(1, 40);
  int hits = 0, misses = 0;
  for (int i = 0; i < 1500; ++i) {
    std::vector<Ray> rays;
    if (i % 3 != 2) {  // sibling poses: parallel beams 5 mm about axes a step of 1..3 mm apart
      const Eigen::Vector3d axis =
          (Eigen::Vector3d(0, 0, -1) + 0.4 * Eigen::Vector3d(g(rng), g(rng), 0)).normalized();
      const Eigen::Vector3d at = centre + spread * Eigen::Vector3d(u(rng), u(rng), 0) - 30.0 * axis;
      const Eigen::Vector3d x = axis.unitOrthogonal(), y = axis.cross(x);
      const int poses = 1 + i % 5;
      for (int k = 0; k < poses; ++k) {
        const Eigen::Vector3d o = at + (1.0 + 2.0 * (k % 2)) * (k < 2 ? x : y) * (k % 2 ? 1 : -1);
        for (int b = 0; b < 3; ++b) {
          const double t = 2.0943951023931953 * b;
          rays.push_back({o + 5.0 * (std::cos(t) * x + std::sin(t) * y), axis, i % 4 == 0 ? 29.0 : 36.0});
        }
      }
    } else {
      const int n = count(rng);
      for (int k = 0; k < n; ++k)
        rays.push_back({centre + spread * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                        Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized(), k % 5 == 0 ? 20.0 : 1e30});
    }
    std::vector<std::optional<RayHit>> packet(rays.size());
    scene.intersectMany(rays, packet);
    for (std::size_t k = 0; k < rays.size(); ++k) {
      const auto single = scene.intersect(rays[k]);
      ASSERT_EQ(packet[k].has_value(), single.has_value()) << i << " ray " << k;
      if (!single) {
        ++misses;
        continue;
      }
      ++hits;
      ASSERT_EQ(packet[k]->face, single->face) << i << " ray " << k;
      ASSERT_EQ(packet[k]->distance, single->distance) << i << " ray " << k;  // bit for bit
      ASSERT_EQ(packet[k]->normal, single->normal);
    }
  }
  EXPECT_GT(hits, 3000);
  EXPECT_GT(misses, 300);
}

TEST(EmbreeScene, PacketsEqualSingleRaysOnTheBowl) {
  const TriangleMesh bowl = meshes::makePiece("bowl");
  const Aabb box = boundingBox(bowl);
  expectPacketsEqualSingleRays(bowl, 0.5 * (box.min + box.max), 0.6 * box.extent().x(), 5);
}

TEST(EmbreeScene, PacketsEqualSingleRaysOnAPlate) {
  expectPacketsEqualSingleRays(meshes::flatPlate(200, 200, 5), Eigen::Vector3d(0, 0, 0), 110.0, 6);
}

TEST(EmbreeScene, EmptyMeshIsAnInputError) { EXPECT_THROW(EmbreeScene(TriangleMesh{}), InputError); }

}  // namespace
}  // namespace csfa
