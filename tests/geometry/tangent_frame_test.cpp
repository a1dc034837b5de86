#include "csfa/geometry/tangent_frame.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "csfa/geometry/unit_vector.h"

namespace csfa {
namespace {

bool sameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

// The frame as Section 2 defines it, computed afresh with Eigen's normalized() every time.
TangentFrame freshFrame(const Eigen::Vector3d& normal) {
  const Eigen::Vector3d n = normal.normalized();
  int i = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(n[k]) < std::abs(n[i])) i = k;
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(i);
  const Eigen::Vector3d x = (e - e.dot(n) * n).normalized();
  return {x, n.cross(x)};
}

// Unit normals as a scan has them (a reading's n / |n|, many already unit to the last bit), their
// negations (the sensor's axis), and axis normals with zeros of either sign.
std::vector<Eigen::Vector3d> scanLikeNormals() {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < 4000; ++i) {
    Eigen::Vector3d v(g(rng), g(rng), g(rng));
    v /= v.norm();
    out.push_back(v);
    out.push_back(-v);
    out.push_back(3.0 * v);
  }
  for (double a : {0.0, -0.0})
    for (double b : {0.0, -0.0})
      for (double c : {1.0, -1.0}) {
        out.emplace_back(a, b, c);
        out.emplace_back(c, a, b);
        out.emplace_back(a, c, b);
      }
  return out;
}

TEST(UnitVector, IsEigensNormalizedBitForBit) {
  for (const Eigen::Vector3d& v : scanLikeNormals())
    ASSERT_TRUE(sameBits(unitVector(v), v.normalized())) << v.transpose();
  EXPECT_TRUE(sameBits(unitVector(Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero()));
  EXPECT_TRUE(unitVector(Eigen::Vector3d(NAN, 0, 1)).hasNaN());
}

// The premise unitVector() rests on, checked on the machine's own square root (IEEE 754 asks for it
// correctly rounded): were another squared norm to give 1, unitVector() would skip a division that
// changes the vector, and the bit-for-bit test above is where that would show.
TEST(UnitVector, OnlyOneAndOnePlusAnUlpHaveTheSquareRootOne) {
  // The doubles within a thousand ulps of 1 either side.
  double s = 1.0;
  for (int k = 0; k < 1000; ++k) s = std::nextafter(s, 0.0);
  int ones = 0;
  for (int k = 0; k < 2000; ++k, s = std::nextafter(s, 2.0)) {
    const bool one = std::sqrt(s) == 1.0;
    EXPECT_EQ(one, s == 1.0 || s == 1.0 + 0x1p-52) << s;
    ones += one;
  }
  EXPECT_EQ(ones, 2);
}

// unitVector() in place of normalized() changes no frame.
TEST(TangentFrame, ScanNormalsGiveTheBitsOfAFrameFromEigensNormalized) {
  for (const Eigen::Vector3d& n : scanLikeNormals()) {
    const TangentFrame got = tangentFrame(n), want = freshFrame(n);
    ASSERT_TRUE(sameBits(got.x, want.x) && sameBits(got.y, want.y)) << n.transpose();
  }
}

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
