// The open list's storage (planner/internal/open_list.h): entries derived from their parent point and a
// direction come back bit for bit, and only the others are kept whole.
#include "planner/internal/open_list.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstring>
#include <deque>
#include <random>

#include "csfa/geometry/tangent_frame.h"

namespace csfa {
namespace {

bool sameBits(const Hypothesis& a, const Hypothesis& b) {
  return std::memcmp(a.point.data(), b.point.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.normal.data(), b.normal.data(), 3 * sizeof(double)) == 0 && a.parent == b.parent;
}

// Points with random (not quite unit) normals; from each, the lifo neighbours (+-x, +-y of the tangent
// frame) and the scanline ones (+-(n x x), +-(n x y)) as the planner computes them, a neighbour 1e-7 mm
// off and the start (no parent), pushed at both ends and popped at random: the list gives the
// oracle deque's entries bit for bit, and keeps whole only the two kinds it cannot derive.
TEST(OpenListStorage, DerivedEntriesComeBackBitForBit) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 9);
  std::vector<Eigen::Vector3d> points, normals;
  points.reserve(4000);
  normals.reserve(4000);
  const double d = 1.7;
  internal::OpenList list;
  list.deriveFrom(points, normals, d);
  std::deque<std::pair<Hypothesis, bool>> oracle;  // entry, kept whole
  std::size_t whole = 0;
  auto push = [&](const Hypothesis& h, bool front, bool isWhole) {
    front ? list.push_front(h) : list.push_back(h);
    front ? oracle.push_front({h, isWhole}) : oracle.push_back({h, isWhole});
    whole += isWhole;
  };
  auto pop = [&] {
    ASSERT_TRUE(sameBits(list.back(), oracle.back().first)) << "parent " << oracle.back().first.parent;
    whole -= oracle.back().second;
    list.pop_back();
    oracle.pop_back();
  };
  push({Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::UnitZ(), -1}, false, true);
  for (int j = 0; j < 3000; ++j) {
    const Eigen::Vector3d p(100 * g(rng), 100 * g(rng), 10 * g(rng));
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * (1.0 + 1e-15 * g(rng));
    points.push_back(p);
    normals.push_back(n);
    const TangentFrame f = tangentFrame(n);
    const Eigen::Vector3d dirs[8] = {-f.x,          f.x,          -f.y,          f.y,
                                     -n.cross(f.x), n.cross(f.x), -n.cross(f.y), n.cross(f.y)};
    for (const Eigen::Vector3d& dir : dirs)
      if (pick(rng) < 5) push({p + d * dir, n, j}, pick(rng) == 0, false);
    if (pick(rng) == 0) {
      Eigen::Vector3d off = p + d * f.x;
      off.x() += 1e-7;  // a ulp would not do: -(n x y) may round to the same point as x
      push({off, n, j}, false, true);
    }
    while (!oracle.empty() && pick(rng) < 4) pop();
    ASSERT_EQ(list.size(), oracle.size());
    ASSERT_EQ(list.explicitEntries(), whole);
  }
  while (!oracle.empty()) pop();
  EXPECT_EQ(list.explicitEntries(), 0u);
}

}  // namespace
}  // namespace csfa
