#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <tuple>
#include <vector>

#include "csfa/memory/visited_memory.h"

namespace csfa {
namespace {

TEST(ProximityMemory, AgreesWithABruteForceBallTest) {
  MemoryOptions o;
  o.radius = 2.0;  // exclusion radius
  o.workspace = Aabb{Eigen::Vector3d::Constant(-50), Eigen::Vector3d::Constant(50)};
  o.backend = MemoryBackend::Proximity;
  auto memory = makeVisitedMemory(o);
  std::vector<Eigen::Vector3d> stored;
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-40, 40);
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng) * 0.05);  // near a plane: many close calls
    bool near = false;
    for (const auto& q : stored) near = near || (q - p).norm() < 2.0;
    ASSERT_EQ(memory->occupied(p), near) << i;
    if (i % 2 == 0) {
      ASSERT_EQ(memory->occupy(p), !near) << i;
      if (!near) stored.push_back(p);
    }
  }
  EXPECT_EQ(memory->occupiedLeaves(), stored.size());
  EXPECT_TRUE(memory->occupied(Eigen::Vector3d(60, 0, 0)));  // outside the workspace
  EXPECT_FALSE(memory->occupy(Eigen::Vector3d(60, 0, 0)));
}

// The proximity memory as it was before its points were stored compactly: every point as doubles in
// cells of 2r, a query looking at the same 8 cells and deciding |x - p|^2 < r^2 in double. The compact
// memory must give its answers bit for bit (scan outputs depend on them), also at distances of r itself.
class PlainBalls {
 public:
  PlainBalls(const Aabb& box, double r) : min_(box.min), box_(box), r2_(r * r), inv_(0.5 / r) {}
  bool occupied(const Eigen::Vector3d& p) const { return !box_.contains(p) || near(p); }
  bool occupy(const Eigen::Vector3d& p) {
    if (!box_.contains(p) || near(p)) return false;
    cells_[key(cell(scaled(p)))].push_back(p);
    return true;
  }

 private:
  using Key = std::tuple<int, int, int>;
  Eigen::Vector3d scaled(const Eigen::Vector3d& p) const { return (p - min_) * inv_; }
  static Eigen::Array3i cell(const Eigen::Vector3d& s) { return s.array().floor().cast<int>(); }
  static Key key(const Eigen::Array3i& c) { return {c.x(), c.y(), c.z()}; }
  bool near(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d s = scaled(p);
    const Eigen::Array3i c = cell(s);
    Eigen::Array3i side;
    for (int k = 0; k < 3; ++k) side[k] = (s[k] - c[k]) < 0.5 ? -1 : 1;
    for (int m = 0; m < 8; ++m) {
      const Eigen::Array3i q(c.x() + ((m & 1) ? side.x() : 0), c.y() + ((m & 2) ? side.y() : 0),
                             c.z() + ((m & 4) ? side.z() : 0));
      const auto it = cells_.find(key(q));
      if (it == cells_.end()) continue;
      for (const Eigen::Vector3d& x : it->second)
        if ((x - p).squaredNorm() < r2_) return true;
    }
    return false;
  }
  Eigen::Vector3d min_;
  Aabb box_;
  double r2_, inv_;
  std::map<Key, std::vector<Eigen::Vector3d>> cells_;
};

// Points of a noisy sheet (as a scan stores them), then queries placed at distance r from stored points
// (r along a random direction, and lattice points r apart), where the compact positions cannot decide
// and the exact points are read back: from memory, and from the file when none are kept in memory.
TEST(ProximityMemory, GivesThePlainDoubleListsAnswersAlsoAtDistanceR) {
  for (const std::size_t inMemory : {std::size_t{1} << 20, std::size_t{0}}) {
    const double r = 1.0 / std::sqrt(2.0);  // the online mode's radius for d = 1
    MemoryOptions o;
    o.radius = r;
    o.workspace = Aabb{Eigen::Vector3d(-420.5, -410.25, -30), Eigen::Vector3d(410, 420, 30)};
    o.backend = MemoryBackend::Proximity;
    o.exactInMemory = inMemory;
    auto memory = makeVisitedMemory(o);
    PlainBalls plain(o.workspace, r);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, 0.01);
    std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI), lift(-1.0, 1.0);
    std::vector<Eigen::Vector3d> stored;
    std::size_t queries = 0, taken = 0;
    for (int j = 0; j < 400; ++j)
      for (int i = 0; i < 400; ++i) {
        const Eigen::Vector3d p(-200.0 + i + noise(rng), -200.0 + j + noise(rng), noise(rng));
        const bool took = memory->occupy(p);
        ASSERT_EQ(took, plain.occupy(p)) << i << " " << j;
        if (took) stored.push_back(p);
        taken += took;
        // A point at r (to rounding) from a stored point, and the four lattice neighbours at one r.
        const Eigen::Vector3d& s = stored[rng() % stored.size()];
        const double a = angle(rng), z = lift(rng) * 0.2;
        const Eigen::Vector3d dir = Eigen::Vector3d(std::cos(a), std::sin(a), z).normalized();
        const Eigen::Vector3d queriesHere[5] = {s + r * dir, s + Eigen::Vector3d(r, 0, 0),
                                                s - Eigen::Vector3d(r, 0, 0), s + Eigen::Vector3d(0, r, 0),
                                                s + Eigen::Vector3d(0, 0, r)};
        for (const Eigen::Vector3d& q : queriesHere) {
          ASSERT_EQ(memory->occupied(q), plain.occupied(q)) << "query near point " << stored.size();
          ++queries;
        }
      }
    EXPECT_EQ(memory->occupiedLeaves(), taken);
    EXPECT_GT(taken, 100000u);  // beyond a few of the 65536-point blocks the file holds
    EXPECT_EQ(queries, 5u * 160000u);
  }
}

// About 14 bytes per stored point on a scanned sheet (the doubles and list links it replaced took 45-145):
// what lets a 10^7-point scan fit in 1 GB. Exact points kept in memory are not counted (none here).
TEST(ProximityMemory, StoresASheetInUnderTwentyBytesPerPoint) {
  MemoryOptions o;
  o.radius = 1.0 / std::sqrt(2.0);
  o.workspace = Aabb{Eigen::Vector3d(-10, -10, -10), Eigen::Vector3d(510, 510, 10)};
  o.backend = MemoryBackend::Proximity;
  o.exactInMemory = 0;
  auto memory = makeVisitedMemory(o);
  for (int j = 0; j < 500; ++j)
    for (int i = 0; i < 500; ++i) memory->occupy(Eigen::Vector3d(i + 0.001 * j, j, 0.0));
  ASSERT_EQ(memory->occupiedLeaves(), 250000u);
  // The exact points of the block being filled (65536 x 24 bytes) are in memory whatever the limit.
  const double perPoint = double(memory->bytes() - (std::size_t{1} << 16) * 24) / 250000.0;
  EXPECT_LT(perPoint, 20.0);
}

}  // namespace
}  // namespace csfa
