// Principal curvatures against analytic surfaces, each meshed at two densities (a factor 2 apart).
//
// Tolerance. The vertices lie exactly on the surfaces, so the error of a degree-2 jet fitted over a
// geodesic disc of radius rho is the truncation of the higher-order terms. For a sphere the height is
// s^2/(2R) + s^4/(8R^3) + ...; a least-squares quadratic over a uniformly sampled disc absorbs the quartic
// term into the curvature: k_fit = (1/R) (1 + rho^2 / (4 R^2)), a bias that shrinks with the square of
// the mesh spacing (rho = 3 mean edges by default). The measured worst errors follow it: sphere R 50,
// edges 3.8 / 1.9 mm: 1.3% / 0.33% of 1/R (bound 1.28% / 0.32%); jittered cylinder R 30, 2 mm cells: 1.2%
// (bound 1.3%). So each test allows  1.5 rho^2 / (4 Rmin^2) + 0.2%  of 1/Rmin, Rmin the smallest radius
// of curvature of the surface: the derived bias with 50% slack for lopsided neighbourhoods plus a floor
// for rounding and jitter. Where the curvature varies (torus), a quadratic fit over a lopsided disc
// reports the curvature near the disc's centroid rather than at the vertex; the centroid lies within
// rho / 2 of it, so those tests add  (rho / 2) max |dk/ds|  (torus r 40: measured 1.0% of 1/r with 1.5 mm
// cells, allowed about 4.5%). The bias part quarters with each halving of the spacing, which is what the
// two densities check. These errors are irrelevant to Eq. (3): a 3% curvature error moves the leaf of
// d = 3 mm on R = 150 mm by 0.03%.
// Rim vertices (within rho + 2 edges of a boundary) see one-sided discs and are excluded from the
// analytic comparisons; the summary's robust quantile is what protects the leaf width from them.
#include "csfa/curvature/principal_curvatures.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/planner/leaf_width.h"

namespace csfa {
namespace {

constexpr double kPi = std::numbers::pi;
// Allowed absolute error, 1/mm, for a surface whose smallest radius of curvature is rMin (header comment).
// maxGradient: the largest |dk/ds| of the principal curvatures along the surface, 1/mm^2.
double tolerance(const PrincipalCurvatures& c, double rMin, double maxGradient = 0.0) {
  return (1.5 * c.radius * c.radius / (4 * rMin * rMin) + 0.002) / rMin + 0.5 * c.radius * maxGradient;
}

// A (u, v) lattice mapped to 3D by `position`, with interior nodes jittered by up to `jitter` cells
// (seeded), two triangles per cell oriented so that their normal agrees with `outward` (sensor side).
TriangleMesh lattice(int nu, int nv, bool wrapU, bool wrapV, double jitter,
                     const std::function<Eigen::Vector3d(double, double)>& position,
                     const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& outward) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(-jitter, jitter);
  const int cu = wrapU ? nu : nu + 1, cv = wrapV ? nv : nv + 1;
  TriangleMesh m;
  for (int j = 0; j < cv; ++j)
    for (int i = 0; i < cu; ++i) {
      const bool rimU = !wrapU && (i == 0 || i == nu), rimV = !wrapV && (j == 0 || j == nv);
      const double du = rimU ? 0.0 : uniform(rng), dv = rimV ? 0.0 : uniform(rng);
      m.vertices.push_back(position((i + du) / nu, (j + dv) / nv));
    }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>((j % cv) * cu + (i % cu)); };
  auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    const Eigen::Vector3d& pa = m.vertices[a];
    const Eigen::Vector3d n = (m.vertices[b] - pa).cross(m.vertices[c] - pa);
    if (n.dot(outward((pa + m.vertices[b] + m.vertices[c]) / 3.0)) >= 0.0)
      m.faces.push_back({a, b, c});
    else
      m.faces.push_back({a, c, b});
  };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      add(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      add(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

// Square [-h, h]^2 of height field z = f(x, y), normals +z, cell size `cell`.
TriangleMesh heightField(double h, double cell, const std::function<double(double, double)>& f) {
  const int n = static_cast<int>(std::lround(2 * h / cell));
  return lattice(
      n, n, false, false, 0.3,
      [&](double u, double v) {
        const double x = -h + 2 * h * u, y = -h + 2 * h * v;
        return Eigen::Vector3d(x, y, f(x, y));
      },
      [](const Eigen::Vector3d&) { return Eigen::Vector3d::UnitZ(); });
}

// Open cylinder of radius r about the z axis, z in [0, length], normals outward.
TriangleMesh cylinder(double r, double length, double cell) {
  const int nu = static_cast<int>(std::lround(2 * kPi * r / cell)),
            nv = static_cast<int>(std::lround(length / cell));
  return lattice(
      nu, nv, true, false, 0.3,
      [&](double u, double v) {
        return Eigen::Vector3d(r * std::cos(2 * kPi * u), r * std::sin(2 * kPi * u), length * v);
      },
      [](const Eigen::Vector3d& p) { return Eigen::Vector3d(p.x(), p.y(), 0.0); });
}

// Closed torus: major radius R about the z axis, minor radius r, normals outward. u around the z axis,
// v around the tube (v = 0 on the outer equator).
TriangleMesh torus(double R, double r, double cell) {
  const int nu = static_cast<int>(std::lround(2 * kPi * (R + r) / cell)),
            nv = static_cast<int>(std::lround(2 * kPi * r / cell));
  return lattice(
      nu, nv, true, true, 0.3,
      [&](double u, double v) {
        const double rho = R + r * std::cos(2 * kPi * v);
        return Eigen::Vector3d(rho * std::cos(2 * kPi * u), rho * std::sin(2 * kPi * u),
                               r * std::sin(2 * kPi * v));
      },
      [R](const Eigen::Vector3d& p) {
        const Eigen::Vector3d core = R * Eigen::Vector3d(p.x(), p.y(), 0.0).normalized();
        return Eigen::Vector3d(p - core);
      });
}

// Keeps vertices farther than `margin` from every boundary edge's endpoints (all rims here are lattice
// rows, so the endpoint distance is within a cell of the true one).
std::vector<bool> interior(const TriangleMesh& mesh, double margin) {
  const auto edges = boundaryEdges(mesh);
  std::vector<bool> keep(mesh.vertices.size(), true);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    for (const auto& e : edges)
      if ((mesh.vertices[v] - mesh.vertices[e[0]]).norm() < margin) {
        keep[v] = false;
        break;
      }
  return keep;
}

double rimMargin(const PrincipalCurvatures& c) { return c.radius + 2 * c.meanEdge; }

struct Density {
  const char* name;
  double cell;  // mm
};
const Density kDensities[] = {{"coarse", 2.0}, {"dense", 1.0}};

// Regression: a flat plate exported as two triangles (four vertices, as CAD exports triangulate a flat
// face) was refused as "a tiny component", and --auto-leaf with it. Too few vertices for the jet, but all
// in one plane: curvature 0 at every vertex, directions tangent. A lone triangle is flat too.
TEST(PrincipalCurvatures, ACoarselyTriangulatedFlatFaceIsFlatWithoutAFit) {
  TriangleMesh quad;
  quad.vertices = {{0, 0, 5}, {100, 0, 5}, {100, 100, 5}, {0, 100, 5}};
  quad.faces = {{0, 1, 2}, {0, 2, 3}};
  TriangleMesh tilted = quad;  // the same plate turned about x by 30 degrees
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.5235987755982988, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (Eigen::Vector3d& v : tilted.vertices) v = r * v;
  TriangleMesh triangle;
  triangle.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  triangle.faces = {{0, 1, 2}};
  for (const TriangleMesh* m : {&quad, &tilted, &triangle}) {
    const PrincipalCurvatures c = principalCurvatures(*m);
    ASSERT_EQ(c.k1.size(), m->vertices.size());
    for (std::size_t v = 0; v < m->vertices.size(); ++v) {
      EXPECT_EQ(c.k1[v], 0.0);
      EXPECT_EQ(c.k2[v], 0.0);
      EXPECT_NEAR(c.d1[v].dot(c.normals[v]), 0.0, 1e-12);
      EXPECT_NEAR(c.d2[v].dot(c.normals[v]), 0.0, 1e-12);
      EXPECT_NEAR(c.d1[v].dot(c.d2[v]), 0.0, 1e-12);
    }
    EXPECT_EQ(summarizeCurvature(c).robustMax, 0.0);
  }
  // Lifted off the plane by a millimetre at one corner, the quad is no longer flat: refused.
  TriangleMesh bent = quad;
  bent.vertices[2].z() += 1.0;
  EXPECT_THROW(principalCurvatures(bent), InputError);
}

TEST(PrincipalCurvatures, PlaneIsFlat) {
  for (const Density& d : kDensities) {
    SCOPED_TRACE(d.name);
    const TriangleMesh m = heightField(30, d.cell, [](double, double) { return 0.0; });
    const PrincipalCurvatures c = principalCurvatures(m);
    ASSERT_EQ(c.k1.size(), m.vertices.size());
    // A quadratic jet reproduces a plane exactly, rim vertices included: only rounding remains.
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      EXPECT_NEAR(c.k1[v], 0.0, 1e-9);
      EXPECT_NEAR(c.k2[v], 0.0, 1e-9);
      EXPECT_NEAR(c.normals[v].z(), 1.0, 1e-12);
    }
  }
}

TEST(PrincipalCurvatures, SphereFromOutsideIsPositiveOneOverR) {
  constexpr double R = 50;
  // The icosphere's level follows its radius: sphere(50) has ~1.7 mm edges, sphere(25) scaled by 2 has
  // ~3.4 mm edges at the same radius.
  TriangleMesh coarse = meshes::sphere(25);
  for (auto& p : coarse.vertices) p *= 2.0;
  const TriangleMesh dense = meshes::sphere(R);
  for (const TriangleMesh* m : {static_cast<const TriangleMesh*>(&coarse), &dense}) {
    const PrincipalCurvatures c = principalCurvatures(*m);
    double worst = 0;
    for (std::size_t v = 0; v < m->vertices.size(); ++v) {
      worst = std::max({worst, std::abs(c.k1[v] - 1 / R), std::abs(c.k2[v] - 1 / R)});
      EXPECT_GE(c.k1[v], c.k2[v]);
      EXPECT_GT(c.normals[v].dot(m->vertices[v].normalized()), 0.999);
    }
    EXPECT_LT(worst, tolerance(c, R)) << "mean edge " << c.meanEdge;
  }
}

TEST(PrincipalCurvatures, BowlFromInsideIsNegative) {
  constexpr double R = 150;
  const TriangleMesh m = meshes::bowl(R);
  const PrincipalCurvatures c = principalCurvatures(m);
  const double tol = tolerance(c, R);
  const std::vector<bool> keep = interior(m, rimMargin(c));
  std::size_t checked = 0;
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    if (!keep[v]) continue;
    ++checked;
    EXPECT_NEAR(c.k1[v], -1 / R, tol);
    EXPECT_NEAR(c.k2[v], -1 / R, tol);
  }
  EXPECT_GT(checked, m.vertices.size() * 9 / 10);
}

TEST(PrincipalCurvatures, CylinderIsOneOverRAroundAndZeroAlong) {
  constexpr double R = 30;
  for (const Density& d : kDensities) {
    SCOPED_TRACE(d.name);
    const TriangleMesh m = cylinder(R, 80, d.cell);
    const PrincipalCurvatures c = principalCurvatures(m);
    const double tol = tolerance(c, R);
    const std::vector<bool> keep = interior(m, rimMargin(c));
    std::size_t checked = 0;
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      if (!keep[v]) continue;
      ++checked;
      EXPECT_NEAR(c.k1[v], 1 / R, tol);
      EXPECT_NEAR(c.k2[v], 0.0, tol);
      // k2 runs along the axis, k1 around it.
      EXPECT_GT(std::abs(c.d2[v].z()), 0.99);
      EXPECT_LT(std::abs(c.d1[v].z()), 0.15);
    }
    EXPECT_GT(checked, m.vertices.size() / 2);
  }
}

TEST(PrincipalCurvatures, SaddleIsPlusMinusOneOverRAtTheOrigin) {
  constexpr double R = 40;
  for (const Density& d : kDensities) {
    SCOPED_TRACE(d.name);
    const TriangleMesh m =
        heightField(20, d.cell, [](double x, double y) { return (x * x - y * y) / (2 * R); });
    const PrincipalCurvatures c = principalCurvatures(m);
    const double tol = tolerance(c, R);
    std::size_t origin = 0;
    for (std::size_t v = 0; v < m.vertices.size(); ++v)
      if (m.vertices[v].head<2>().norm() < m.vertices[origin].head<2>().norm()) origin = v;
    ASSERT_LT(m.vertices[origin].head<2>().norm(), d.cell);
    // Normal +z: along x the surface rises towards the sensor (concave, -1/R), along y it falls away
    // (convex, +1/R). The jitter moves the nearest vertex up to 0.3 cells off the origin, where the
    // curvatures differ from +-1/R by O((x^2 + y^2) / R^2) < 0.1%.
    EXPECT_NEAR(c.k1[origin], 1 / R, tol);
    EXPECT_NEAR(c.k2[origin], -1 / R, tol);
    EXPECT_GT(std::abs(c.d1[origin].y()), 0.99);
    EXPECT_GT(std::abs(c.d2[origin].x()), 0.99);
    // Gaussian curvature k1 k2 is negative everywhere inside.
    const std::vector<bool> keep = interior(m, rimMargin(c));
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      if (keep[v]) {
        EXPECT_LT(c.k1[v] * c.k2[v], 0.0);
      }
    }
  }
}

TEST(PrincipalCurvatures, TorusFollowsTheMeridianFormula) {
  constexpr double R = 100, r = 40;
  // Coarser cells than elsewhere (3 and 1.5 mm) keep the dense torus at 25k vertices; rho / r stays 0.13.
  for (const Density& d : {Density{"coarse", 3.0}, Density{"dense", 1.5}}) {
    SCOPED_TRACE(d.name);
    const TriangleMesh m = torus(R, r, d.cell);
    const PrincipalCurvatures c = principalCurvatures(m);
    // dk2/ds = -R sin v / (r (R + r cos v)^2) along the meridian (k1 = 1/r is constant).
    double gradient = 0.0;
    for (int i = 0; i < 3600; ++i) {
      const double v = 2 * kPi * i / 3600;
      gradient = std::max(gradient, std::abs(R * std::sin(v) / (r * std::pow(R + r * std::cos(v), 2))));
    }
    const double tol = tolerance(c, r, gradient);
    std::size_t checked = 0;
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      const Eigen::Vector3d& p = m.vertices[v];
      if (std::abs(std::atan2(p.y(), p.x())) > 0.05) continue;  // the meridian u ~ 0 (jittered)
      const double rho = Eigen::Vector2d(p.x(), p.y()).norm();
      const double cosV = (rho - R) / r;  // v from the actual vertex position, not the lattice index
      ++checked;
      // Around the tube +1/r (convex); along the parallel cos v / (R + r cos v): convex outside,
      // saddle-shaped on the inner half (cos v < 0).
      EXPECT_NEAR(c.k1[v], 1 / r, tol) << "cos v " << cosV;
      EXPECT_NEAR(c.k2[v], cosV / (R + r * cosV), tol) << "cos v " << cosV;
    }
    EXPECT_GT(checked, 40u);
  }
}

TEST(PrincipalCurvatures, DenseAndCoarseMeshesAgreeWithAGivenRadius) {
  // The same geodesic radius in mm on two tessellations: the fits see the same patch of surface.
  constexpr double R = 30;
  PrincipalCurvatureOptions o;
  o.radius = 6.0;
  const PrincipalCurvatures coarse = principalCurvatures(cylinder(R, 80, 2.0), o);
  const PrincipalCurvatures dense = principalCurvatures(cylinder(R, 80, 1.0), o);
  EXPECT_EQ(coarse.radius, 6.0);
  const CurvatureSummary a = summarizeCurvature(coarse), b = summarizeCurvature(dense);
  EXPECT_NEAR(a.quantiles[0][1], b.quantiles[0][1], 0.01 / R);  // medians
  EXPECT_NEAR(a.quantiles[0][1], 1 / R, 0.01 / R);
}

TEST(PrincipalCurvatures, SmallRadiusGrowsUntilTheJetIsDetermined) {
  PrincipalCurvatureOptions o;
  o.radius = 0.5;   // below every edge: the neighbourhood is the vertex alone until it grows
  o.maxGrowth = 8;  // up to 0.5 * 1.5^8 = 12.8 mm
  const TriangleMesh m = cylinder(30, 40, 2.0);
  const PrincipalCurvatures c = principalCurvatures(m, o);
  EXPECT_EQ(c.grown, m.vertices.size());
  EXPECT_GE(c.minNeighbourhood, 12u);  // twice the 6 coefficients of a quadratic jet
  o.maxGrowth = 2;                     // 0.5 * 1.5^2 mm still holds one vertex
  EXPECT_THROW(principalCurvatures(m, o), InputError);
}

TEST(PrincipalCurvatures, RejectsTinyComponentsAndBadOptions) {
  // A tetrahedron: four vertices, too few for the jet, and not in one plane.
  TriangleMesh tetrahedron;
  tetrahedron.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetrahedron.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  try {
    principalCurvatures(tetrahedron);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not all in one plane"), std::string::npos) << e.what();
  }
  EXPECT_THROW(principalCurvatures(TriangleMesh{}), InputError);
  const TriangleMesh plane = heightField(5, 1.0, [](double, double) { return 0.0; });
  PrincipalCurvatureOptions o;
  o.jetDegree = 5;
  EXPECT_THROW(principalCurvatures(plane, o), ParameterError);
  o = {};
  o.radius = -1;
  EXPECT_THROW(principalCurvatures(plane, o), ParameterError);
  o = {};
  o.minPoints = 3;  // below the 6 coefficients: raised to 6, still works
  EXPECT_NO_THROW(principalCurvatures(plane, o));
}

TEST(CurvatureSummary, WeightedQuantileMatchesHandComputedValues) {
  const std::vector<double> values = {4, 1, 3, 2};
  EXPECT_EQ(weightedQuantile(values, {1, 1, 1, 1}, 0.5), 2);
  EXPECT_EQ(weightedQuantile(values, {1, 1, 1, 1}, 0.51), 3);
  EXPECT_EQ(weightedQuantile(values, {1, 1, 1, 1}, 1.0), 4);
  EXPECT_EQ(weightedQuantile(values, {1, 1, 1, 1}, 0.0), 1);
  // The value 4 carries 90% of the weight.
  EXPECT_EQ(weightedQuantile(values, {9, 1 / 3.0, 1 / 3.0, 1 / 3.0}, 0.2), 4);
  EXPECT_THROW(weightedQuantile(values, {1, 1, 1, 1}, 1.5), ParameterError);
  EXPECT_THROW(weightedQuantile(values, {0, 0, 0, 0}, 0.5), ParameterError);
}

TEST(CurvatureSummary, SphereGivesTheEquationThreeLeaf) {
  constexpr double R = 50;
  const PrincipalCurvatures c = principalCurvatures(meshes::sphere(R));
  const double tol = tolerance(c, R);
  CurvatureSummaryOptions o;
  o.step = 3.0;
  o.bins = 10;
  const CurvatureSummary s = summarizeCurvature(c, o);
  EXPECT_NEAR(s.robustMax, 1 / R, tol);
  EXPECT_NEAR(s.area, 4 * kPi * R * R, 0.01 * 4 * kPi * R * R);  // inscribed icosphere: slightly less
  EXPECT_LE(s.robustMax, s.maxAbs);
  ASSERT_EQ(s.quantiles.size(), 4u);
  for (std::size_t i = 1; i < s.quantiles.size(); ++i) EXPECT_LE(s.quantiles[i - 1][1], s.quantiles[i][1]);
  ASSERT_TRUE(s.leafWidth);
  EXPECT_DOUBLE_EQ(*s.leafWidth, leafWidthForCurvature(3.0, s.robustMax));
  EXPECT_DOUBLE_EQ(s.maxStep, 2 / s.robustMax);
  std::size_t total = 0;
  for (const std::size_t n : s.binCounts) total += n;
  EXPECT_EQ(total, c.k1.size());
  EXPECT_EQ(s.binEdges.size(), 11u);
  EXPECT_DOUBLE_EQ(s.binEdges.back(), s.maxAbs);
  // Above 2 / kappa Eq. (3) has no positive solution: no leaf is reported.
  o.step = 2.5 * R;
  EXPECT_FALSE(summarizeCurvature(c, o).leafWidth);
}

TEST(CurvatureSummary, OneBadVertexDoesNotMoveTheRobustMaximum) {
  constexpr double R = 50;
  PrincipalCurvatures c = principalCurvatures(meshes::sphere(R));
  const double before = summarizeCurvature(c).robustMax;
  c.k1[17] = 10.0;  // a badly fitted sliver
  const CurvatureSummary s = summarizeCurvature(c);
  EXPECT_DOUBLE_EQ(s.maxAbs, 10.0);
  // The quantile's rank moves by one vertex, whose curvature equals its neighbour's to rounding.
  EXPECT_NEAR(s.robustMax, before, 1e-9 / R);
}

}  // namespace
}  // namespace csfa
