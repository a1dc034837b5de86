#include "csfa/geometry/tangent_frame.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace csfa {
namespace {

TEST(TangentFrame, OrthonormalRightHandedOnRandomNormals) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const TangentFrame f = tangentFrame(n);
    EXPECT_NEAR(f.x.norm(), 1.0, 1e-12);
    EXPECT_NEAR(f.y.norm(), 1.0, 1e-12);
    EXPECT_NEAR(f.x.dot(n), 0.0, 1e-12);
    EXPECT_NEAR(f.y.dot(n), 0.0, 1e-12);
    EXPECT_NEAR(f.x.dot(f.y), 0.0, 1e-12);
    EXPECT_NEAR((f.x.cross(f.y) - n).norm(), 0.0, 1e-12);  // y = n x x  =>  x x y = n
  }
}

TEST(TangentFrame, FollowsThePapersSmallestComponentRule) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    int smallest = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(n[k]) < std::abs(n[smallest])) smallest = k;
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(smallest);
    const Eigen::Vector3d expected = (e - e.dot(n) * n).normalized();  // Gram-Schmidt of e_i against n
    EXPECT_NEAR((tangentFrame(n).x - expected).norm(), 0.0, 1e-12);
    // x lies in the plane spanned by e_i and n, and leans towards e_i.
    EXPECT_GT(tangentFrame(n).x.dot(e), 0.0);
  }
}

TEST(TangentFrame, AxisNormals) {
  // n = +z: |n_x| = |n_y| = 0, the first index wins, so x = e1 and y = z x e1 = e2.
  const TangentFrame f = tangentFrame(Eigen::Vector3d::UnitZ());
  EXPECT_NEAR((f.x - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((f.y - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
  const TangentFrame g = tangentFrame(Eigen::Vector3d(0, 0, -5));  // unnormalised input is fine
  EXPECT_NEAR((g.x - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((g.y + Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace csfa
