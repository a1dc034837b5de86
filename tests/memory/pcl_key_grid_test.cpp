#include "memory/internal/pcl_key_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "support/one_step_aside.h"

namespace csfa::internal {
namespace {

// locate() (the SSE2 fast way where it applies) must answer as the three tests it replaces, place and
// key, on points anywhere in and around the workspace and on, or one float/double ulp either side of,
// the tree's leaf planes (where a rounding error would show). The fast way must also be the one taken
// for most points inside the workspace, or the test proves nothing about it.
void compareWithTests(PclKeyGrid& grid, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double w,
                      std::uint64_t seed, bool expectFast = true) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  std::uniform_int_distribution<int> pick(0, 9);
  const Eigen::Vector3d ext = hi - lo;
  std::size_t fast = 0, inside = 0;  // of the points anywhere (on no plane, no face) inside the boxes
  for (int i = 0; i < 300000; ++i) {
    Eigen::Vector3d p;
    bool anywhere = true;
    for (int a = 0; a < 3; ++a) {
      double c = lo[a] + u(rng) * ext[a];
      const int kind = pick(rng);
      anywhere = anywhere && kind > 6;
      if (kind < 5) c = grid.minimum(a) + std::round((c - grid.minimum(a)) / w) * w;  // a leaf plane
      if (kind == 5) c = lo[a];
      if (kind == 6) c = hi[a];
      p[a] = test::oneStepAside(c, pick(rng) % 5);
    }
    const Located byTests = grid.locateByTests(p), at = grid.locate(p);
    ASSERT_EQ(static_cast<int>(at.place), static_cast<int>(byTests.place)) << p.transpose();
    if (byTests.place != Place::Inside) continue;
    ASSERT_EQ(at.key.x, byTests.key.x) << p.transpose();
    ASSERT_EQ(at.key.y, byTests.key.y) << p.transpose();
    ASSERT_EQ(at.key.z, byTests.key.z) << p.transpose();
    if (!anywhere) continue;
    ++inside;
    fast += grid.fastKey(p).has_value();
  }
  EXPECT_GT(inside, 1000u);
#if defined(__SSE2__)
  if (expectFast) {  // the rest: within two leaves of a face, or (the far box) within U / w of a plane
    EXPECT_GT(double(fast), 0.5 * double(inside)) << "fast " << fast << " of " << inside;
  }
#endif
}

TEST(PclKeyGrid, FastKeysAreTheKeysOfTheThreeTests) {
  struct Case {
    double w;
    Eigen::Vector3d lo, hi;
    bool expectFast = true;
  };
  const Case cases[] = {
      {1.0, {-20, -30, -5}, {45, 17, 12}},
      {0.5773502691896258, {-170, -170, -20}, {170, 170, 180}},  // the bowl's Eq. (3) leaf at d = 1
      {1.73205, {-200.5, -180.25, -60}, {190, 170, 90}},
      {0.1, {0, 0, 0}, {6.4, 6.4, 6.4}},           // 2^6 leaves: no re-centring slack
      {2.5, {-1000, 3, 7}, {1000, 43, 9}, false},  // under a leaf thick: never the fast way
      {0.01, {5000, 5000, 0}, {5005, 5010, 2}},    // far from the origin: float ulp ~ 5e-4 leaves
      {3.0, {-1600, -1600, -50}, {1600, 1600, 50}},
  };
  std::uint64_t seed = 1;
  for (const Case& c : cases) {
    PclKeyGrid grid(c.w, c.lo, c.hi);
    compareWithTests(grid, c.lo, c.hi, c.w, seed++, c.expectFast);
  }
}

// After the tree grows (a point outside its box occupied), the fast box and key range follow it.
TEST(PclKeyGrid, FastKeysFollowTheTreeWhenItGrows) {
  const Eigen::Vector3d lo(0, 0, 0), hi(64, 64, 64);  // exactly 2^6 leaves: the float box stops short
  PclKeyGrid grid(1.0, lo, hi);
  const unsigned depth = grid.depth();
  grid.adopt(PclKeyGrid::toFloat({63.9999999, 64.0, 64.0}), false, [](int, std::uint32_t) {});
  EXPECT_GT(grid.depth(), depth);
  compareWithTests(grid, lo, hi, 1.0, 11);
}

TEST(PclKeyGrid, NonFinitePointsTakeTheTests) {
  PclKeyGrid grid(1.0, {0, 0, 0}, {10, 10, 10});
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(nan, 5, 5), Eigen::Vector3d(5, 5, inf),
                                   Eigen::Vector3d(-inf, 5, 5), Eigen::Vector3d(5, 1e300, 5)}) {
    EXPECT_FALSE(grid.fastKey(p).has_value()) << p.transpose();
    EXPECT_EQ(grid.locate(p).place, Place::OutsideWorkspace) << p.transpose();
  }
}

}  // namespace
}  // namespace csfa::internal
