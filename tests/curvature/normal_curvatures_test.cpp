// Curvatures from points and normals only (what a scan measures), against analytic surfaces.
#include "csfa/curvature/normal_curvatures.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "csfa/error.h"

namespace csfa {
namespace {

constexpr double kPi = std::numbers::pi;

struct Cloud {
  std::vector<Eigen::Vector3d> points, normals;
};

// Fibonacci lattice on a sphere of radius R (near-uniform, no grid symmetry), normals outward * sign.
Cloud sphere(double R, std::size_t n, double sign) {
  Cloud c;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1 - z * z), phi = golden * i;
    const Eigen::Vector3d u(r * std::cos(phi), r * std::sin(phi), z);
    c.points.push_back(R * u);
    c.normals.push_back(sign * u);
  }
  return c;
}

// Jittered grid of spacing h over [-half, half]^2 mapped by (x, y) -> point, normal.
template <class F>
Cloud grid(double half, double h, F&& map) {
  Cloud c;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> jitter(-0.3 * h, 0.3 * h);
  const int n = static_cast<int>(std::lround(2 * half / h));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double u = -half + i * h + jitter(rng), v = -half + j * h + jitter(rng);
      const auto [p, nn] = map(u, v);
      c.points.push_back(p);
      c.normals.push_back(nn);
    }
  return c;
}

TEST(NormalCurvatures, SphereAndBowlAreExactWithExactNormals) {
  // n = +-p / R is affine in p: the least-squares shape operator is exact up to rounding.
  constexpr double R = 50;
  for (const double sign : {1.0, -1.0}) {
    const Cloud c = sphere(R, 20000, sign);  // spacing ~1.25 mm
    NormalCurvatureOptions o;
    o.radius = 5.0;
    const NormalCurvatures k = curvaturesFromNormals(c.points, c.normals, o);
    EXPECT_EQ(k.estimated, c.points.size());
    for (std::size_t i = 0; i < c.points.size(); i += 7) {
      EXPECT_NEAR(k.k1[i], sign / R, 1e-9);
      EXPECT_NEAR(k.k2[i], sign / R, 1e-9);
    }
    EXPECT_NEAR(normalCurvatureQuantile(k, 0.995), 1 / R, 1e-9);
  }
}

TEST(NormalCurvatures, CylinderIsExact) {
  constexpr double R = 30;
  const Cloud c = grid(40, 1.0, [&](double u, double v) {
    const double a = u / R;  // arc length u around the axis
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0.0);
    return std::pair{Eigen::Vector3d(R * n + Eigen::Vector3d(0, 0, v)), n};
  });
  const NormalCurvatures k = curvaturesFromNormals(c.points, c.normals, {4.0, 5});
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    if (std::isnan(k.k1[i])) continue;
    EXPECT_NEAR(k.k1[i], 1 / R, 1e-9);
    EXPECT_NEAR(k.k2[i], 0.0, 1e-9);
  }
  EXPECT_GT(k.estimated, c.points.size() * 9 / 10);
}

TEST(NormalCurvatures, SaddleIsPlusMinusOneOverRAtTheOrigin) {
  // n ~ (-x/R, y/R, 1) normalised: the normalisation makes dn non-linear in dp; over a disc of radius rho
  // it shrinks the estimate by about rho^2 / (4 R^2) (0.4% here). Allowed: rho^2 / (2 R^2) of 1/R.
  constexpr double R = 40, rho = 5;
  const Cloud c = grid(15, 0.8, [&](double x, double y) {
    return std::pair{Eigen::Vector3d(x, y, (x * x - y * y) / (2 * R)),
                     Eigen::Vector3d(-x / R, y / R, 1).normalized()};
  });
  std::size_t origin = 0;
  for (std::size_t i = 0; i < c.points.size(); ++i)
    if (c.points[i].head<2>().norm() < c.points[origin].head<2>().norm()) origin = i;
  const NormalCurvatures k = curvaturesFromNormals(c.points, c.normals, {rho, 5});
  const double tol = rho * rho / (2 * R * R) / R;
  EXPECT_NEAR(k.k1[origin], 1 / R, tol);
  EXPECT_NEAR(k.k2[origin], -1 / R, tol);
}

TEST(NormalCurvatures, NoisyNormalsAverageOut) {
  // Tri-laser normals: the plane through three points 5 mm apart with 0.01 mm range noise tilts by about
  // 0.003 rad. Predicted curvature noise: sigma / (rms distance * sqrt(neighbours)) ~ 0.003 / (7 * 12)
  // ~ 4e-5 1/mm with a 10 mm radius and 1.25 mm spacing, i.e. 0.2% of 1/R. Allowed: 1% for the median,
  // and the robust maximum (99.5% quantile) within 10 predicted sigmas of 1/R.
  constexpr double R = 50, sigma = 0.003;
  Cloud c = sphere(R, 20000, 1.0);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, sigma / std::sqrt(2.0));
  for (auto& n : c.normals) {
    const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    n = (n + noise(rng) * t1 + noise(rng) * t2).normalized();
  }
  const NormalCurvatures k = curvaturesFromNormals(c.points, c.normals, {10.0, 5});
  EXPECT_NEAR(normalCurvatureQuantile(k, 0.5), 1 / R, 0.01 / R);
  const double predicted = sigma / (10.0 / std::sqrt(2.0) * std::sqrt(static_cast<double>(k.neighbours[0])));
  EXPECT_NEAR(normalCurvatureQuantile(k, 0.995), 1 / R, 10 * predicted);
}

TEST(NormalCurvatures, SparseOrCollinearNeighbourhoodsGiveNoEstimate) {
  std::vector<Eigen::Vector3d> row, up;
  for (int i = 0; i < 20; ++i) {
    row.emplace_back(i, 0, 0);  // one scan line: S is undetermined across it
    up.emplace_back(0, 0, 1);
  }
  const NormalCurvatures k = curvaturesFromNormals(row, up, {5.0, 3});
  EXPECT_EQ(k.estimated, 0u);
  EXPECT_TRUE(std::isnan(k.k1[10]));
  EXPECT_EQ(normalCurvatureQuantile(k, 0.995), 0.0);
  EXPECT_THROW(curvaturesFromNormals(row, {}, {}), ParameterError);
  EXPECT_THROW(curvaturesFromNormals(row, up, {-1.0, 5}), ParameterError);
}

}  // namespace
}  // namespace csfa
