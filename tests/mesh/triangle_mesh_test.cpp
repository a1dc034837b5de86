// Properties of the plain mesh type: areas, normals, boundary edges, and closestPoint against an
// independent exhaustive oracle.
#include "csfa/mesh/triangle_mesh.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "csfa/error.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

// Unit square in z = 0 as two counter-clockwise triangles (normal +z).
TriangleMesh unitSquare() {
  return {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{{0, 1, 2}}, {{0, 2, 3}}}};
}

// Closed tetrahedron with outward normals.
TriangleMesh tetrahedron() {
  return {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{{0, 2, 1}}, {{0, 1, 3}}, {{1, 2, 3}}, {{0, 3, 2}}}};
}

// A wavy (nx by ny)-cell height field, so that faces are not coplanar.
TriangleMesh wavyGrid(int nx, int ny) {
  return testing::heightField(nx, ny, 1.0, {0, 0},
                              [](double x, double y) { return 0.3 * std::sin(1.3 * x) * std::cos(0.7 * y); });
}

// Closest point on segment ab to p.
Eigen::Vector3d closestOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                 const Eigen::Vector3d& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return a + t * (b - a);
}

// Oracle by a different route than Ericson's Voronoi regions: the plane projection when it falls
// inside the triangle, otherwise the best of the three edges.
double bruteForceDistance(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.faces) {
    const Eigen::Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    const Eigen::Vector3d q = p - n * n.dot(p - a);
    const bool inside = (b - a).cross(q - a).dot(n) >= 0 && (c - b).cross(q - b).dot(n) >= 0 &&
                        (a - c).cross(q - c).dot(n) >= 0;
    if (inside) best = std::min(best, (p - q).norm());
    best = std::min({best, (p - closestOnSegment(p, a, b)).norm(), (p - closestOnSegment(p, b, c)).norm(),
                     (p - closestOnSegment(p, c, a)).norm()});
  }
  return best;
}

TEST(TriangleMesh, AreaNormalAndBoxOfUnitSquare) {
  const TriangleMesh square = unitSquare();
  EXPECT_DOUBLE_EQ(surfaceArea(square), 1.0);
  EXPECT_DOUBLE_EQ(faceArea(square, 0), 0.5);
  EXPECT_TRUE(faceNormal(square, 1).isApprox(Eigen::Vector3d::UnitZ()));
  const Aabb box = boundingBox(square);
  EXPECT_EQ(box.min, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(box.max, Eigen::Vector3d(1, 1, 0));
}

TEST(TriangleMesh, DegenerateFaceHasZeroNormal) {
  const TriangleMesh line{{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{{0, 1, 2}}}};
  EXPECT_EQ(faceNormal(line, 0), Eigen::Vector3d::Zero());
  EXPECT_EQ(faceArea(line, 0), 0.0);
}

TEST(TriangleMesh, TetrahedronNormalsPointOutwards) {
  const TriangleMesh tet = tetrahedron();
  const Eigen::Vector3d centroid(0.25, 0.25, 0.25);
  for (std::size_t f = 0; f < tet.faces.size(); ++f)
    EXPECT_GT(faceNormal(tet, f).dot(tet.vertices[tet.faces[f][0]] - centroid), 0.0) << "face " << f;
}

TEST(TriangleMesh, BoundaryEdgesOfTwoTriangleSquareAreItsFourSides) {
  const auto edges = boundaryEdges(unitSquare());
  ASSERT_EQ(edges.size(), 4u);
  // The diagonal 0-2 is shared by both triangles, so it is not a boundary edge.
  for (const auto& e : edges) EXPECT_FALSE(e[0] == 0 && e[1] == 2);
}

TEST(TriangleMesh, ClosedTetrahedronHasNoBoundaryEdges) { EXPECT_TRUE(boundaryEdges(tetrahedron()).empty()); }

TEST(TriangleMesh, BoundaryEdgesOfGridAreItsRim) {
  EXPECT_EQ(boundaryEdges(wavyGrid(5, 3)).size(), 2u * (5 + 3));
}

TEST(TriangleMesh, ClosestPointAgreesWithBruteForce) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-2.0, 7.0);  // test data only; exactness not needed
  for (const TriangleMesh& mesh : {tetrahedron(), wavyGrid(5, 4)}) {
    for (int i = 0; i < 300; ++i) {
      const Eigen::Vector3d query(coordinate(rng), coordinate(rng), 0.5 * coordinate(rng));
      const ClosestPoint result = closestPoint(mesh, query);
      ASSERT_LT(result.face, mesh.faces.size());
      EXPECT_NEAR(result.distance, bruteForceDistance(mesh, query), 1e-9) << query.transpose();
      EXPECT_NEAR(result.distance, (result.point - query).norm(), 1e-12);
      EXPECT_TRUE(result.normal.isApprox(faceNormal(mesh, result.face)));
      // The point lies in the plane of its face.
      const auto& t = mesh.faces[result.face];
      EXPECT_NEAR(result.normal.dot(result.point - mesh.vertices[t[0]]), 0.0, 1e-9);
    }
  }
}

TEST(TriangleMesh, ClosestPointOnEmptyMeshThrows) {
  EXPECT_THROW(closestPoint(TriangleMesh{}, Eigen::Vector3d::Zero()), InputError);
}

}  // namespace
}  // namespace csfa
