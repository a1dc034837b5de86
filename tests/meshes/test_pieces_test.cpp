// Properties of the paper's test pieces: every piece is a clean, welded, consistently oriented manifold
// facing the scanned side, and each agrees with its analytic surface (area, vertex positions, normals,
// boundary loops, curvature).
#include "csfa/meshes/test_pieces.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numbers>
#include <numeric>
#include <set>
#include <string>

#include "csfa/error.h"
#include "csfa/mesh/load.h"

namespace csfa::meshes {
namespace {

constexpr double kPi = std::numbers::pi;

// Generated once per piece and shared by the tests below.
const TriangleMesh& piece(const std::string& name) {
  static std::map<std::string, TriangleMesh> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, makePiece(name)).first;
  return it->second;
}

std::vector<std::string> pieceNames() {
  std::vector<std::string> names;
  for (const auto& p : pieces()) names.push_back(p.name);
  return names;
}

Eigen::Vector3d centroid(const TriangleMesh& m, std::size_t f) {
  const auto& t = m.faces[f];
  return (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
}

// Number of connected components of the boundary-edge graph (one per rim or hole border, since the
// pieces have no pinched vertices).
std::size_t boundaryLoops(const TriangleMesh& m) {
  const auto edges = boundaryEdges(m);
  std::vector<std::uint32_t> parent(m.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto root = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::set<std::uint32_t> onBoundary;
  for (const auto& e : edges) {
    parent[root(e[0])] = root(e[1]);
    onBoundary.insert(e[0]);
    onBoundary.insert(e[1]);
  }
  std::set<std::uint32_t> roots;
  for (auto v : onBoundary) roots.insert(root(v));
  return roots.size();
}

double maxChordSag(const TriangleMesh& m, const std::function<double(const Eigen::Vector3d&)>& distance) {
  double worst = 0;
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    worst = std::max(worst, std::abs(distance(centroid(m, f))));
  return worst;
}

double longestEdge(const TriangleMesh& m) {
  double longest = 0;
  for (const auto& t : m.faces)
    for (int k = 0; k < 3; ++k)
      longest = std::max(longest, (m.vertices[t[k]] - m.vertices[t[(k + 1) % 3]]).norm());
  return longest;
}

class EveryPiece : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryPiece, IsAWeldedManifoldWithoutDegenerateFaces) {
  const TriangleMesh& m = piece(GetParam());
  ASSERT_FALSE(m.faces.empty());
  EXPECT_LE(m.faces.size(), 250000u);
  // Facets small against the 3 mm step and the 5 mm beam circle.
  EXPECT_LE(longestEdge(m), 4.0);

  std::map<std::array<std::uint32_t, 2>, int> undirected;
  std::set<std::array<std::uint32_t, 2>> directed;
  std::vector<bool> used(m.vertices.size(), false);
  std::size_t degenerate = 0, repeatedDirected = 0, nonManifold = 0;
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const auto& t = m.faces[f];
    for (auto i : t) {
      ASSERT_LT(i, m.vertices.size());
      used[i] = true;
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || faceArea(m, f) < 1e-4) ++degenerate;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (!directed.insert({a, b}).second) ++repeatedDirected;
      if (++undirected[{std::min(a, b), std::max(a, b)}] == 3) ++nonManifold;
    }
  }
  EXPECT_EQ(degenerate, 0u);
  EXPECT_EQ(nonManifold, 0u) << "edges used by more than two faces";
  EXPECT_EQ(repeatedDirected, 0u) << "inconsistent orientation: a directed edge used twice";
  EXPECT_TRUE(std::all_of(used.begin(), used.end(), [](bool u) { return u; })) << "unused vertices";

  // Welded: no two vertices share a position.
  std::set<std::array<double, 3>> positions;
  for (const auto& v : m.vertices) positions.insert({v.x(), v.y(), v.z()});
  EXPECT_EQ(positions.size(), m.vertices.size());
  for (const auto& v : m.vertices) ASSERT_TRUE(v.allFinite());
}

TEST_P(EveryPiece, PassesTheLoadersValidationAndSurvivesAnStlRoundTrip) {
  const TriangleMesh& m = piece(GetParam());
  const LoadResult checked = validateMesh(m, GetParam());
  EXPECT_EQ(checked.droppedDegenerateFaces, 0u);
  EXPECT_EQ(checked.mesh.vertices.size(), m.vertices.size());
  EXPECT_EQ(checked.mesh.faces.size(), m.faces.size());

  // STL stores float32 positions; the pieces' edges are long enough for welding to restore the topology.
  const std::string path = ::testing::TempDir() + "csfa_piece_" + GetParam() + ".stl";
  writeStl(m, path);
  const LoadResult loaded = loadMesh(path);
  std::remove(path.c_str());
  EXPECT_EQ(loaded.mesh.vertices.size(), m.vertices.size());
  EXPECT_EQ(loaded.mesh.faces.size(), m.faces.size());
  EXPECT_EQ(boundaryEdges(loaded.mesh).size(), boundaryEdges(m).size());
  EXPECT_NEAR(surfaceArea(loaded.mesh), surfaceArea(m), 1e-5 * surfaceArea(m));
}

TEST_P(EveryPiece, InfoIsConsistent) {
  const PieceInfo& info = pieceInfo(GetParam());
  EXPECT_EQ(info.name, GetParam());
  EXPECT_FALSE(info.description.empty());
  EXPECT_EQ(info.description.find('\n'), std::string::npos);
  EXPECT_GE(info.kappaMax, 0.0);
  EXPECT_DOUBLE_EQ(info.defaultStep, 3.0);
  // The step must leave a positive leaf width (Eq. 3 of the paper): kappa * d < 2.
  EXPECT_LT(info.kappaMax * info.defaultStep, 2.0);
}

INSTANTIATE_TEST_SUITE_P(TestPieces, EveryPiece, ::testing::ValuesIn(pieceNames()),
                         [](const auto& param) { return param.param; });

TEST(TestPieces, ListIsInTheDocumentedOrder) {
  const std::vector<std::string> expected = {"flat_plate",
                                             "plate_with_voids",
                                             "plate_with_cutout",
                                             "aerofoil",
                                             "pipe_with_hole",
                                             "sphere",
                                             "bowl",
                                             "doubly_curved_aerofoil",
                                             "saddle",
                                             "torus",
                                             "l_bracket",
                                             "filleted_box",
                                             "stiffened_panel",
                                             "creases"};
  EXPECT_EQ(pieceNames(), expected);
}

TEST(TestPieces, UnknownNameListsTheValidOnes) {
  try {
    makePiece("teapot");
    FAIL() << "expected ParameterError";
  } catch (const ParameterError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("teapot"), std::string::npos);
    for (const auto& name : pieceNames()) EXPECT_NE(what.find(name), std::string::npos) << name;
  }
  EXPECT_THROW(pieceInfo(""), ParameterError);
}

TEST(FlatPlate, IsTheCentredRectangleFacingUp) {
  const TriangleMesh m = flatPlate(200, 120, 5);
  EXPECT_NEAR(surfaceArea(m), 200.0 * 120.0, 1e-6);
  const Aabb box = boundingBox(m);
  EXPECT_NEAR(box.min.x(), -100, 1e-12);
  EXPECT_NEAR(box.max.y(), 60, 1e-12);
  for (const auto& v : m.vertices) EXPECT_EQ(v.z(), 0.0);
  for (std::size_t f = 0; f < m.faces.size(); ++f) EXPECT_GT(faceNormal(m, f).z(), 0.999);
  EXPECT_EQ(boundaryLoops(m), 1u);
  EXPECT_EQ(boundaryEdges(m).size(), 2u * (40 + 24));
  EXPECT_THROW(flatPlate(-1, 10, 1), ParameterError);
}

TEST(PlateWithVoids, AreaIsPlateMinusVoids) {
  const TriangleMesh& m = piece("plate_with_voids");
  const PlateWithVoidsOptions o;
  double voidArea = 0;
  for (const auto& v : o.voids) voidArea += kPi * v.radius * v.radius;
  // The inscribed polygons of the borders add well under 0.01 % of the plate.
  EXPECT_NEAR(surfaceArea(m), o.width * o.height - voidArea, 1e-4 * o.width * o.height);
  for (std::size_t f = 0; f < m.faces.size(); ++f) EXPECT_GT(faceNormal(m, f).z(), 0.999);
}

TEST(PlateWithVoids, HasOneRimAndOneBorderPerVoid) {
  const TriangleMesh& m = piece("plate_with_voids");
  const PlateWithVoidsOptions o;
  EXPECT_GE(o.voids.size(), 4u);
  EXPECT_EQ(boundaryLoops(m), 1 + o.voids.size());
  // No vertex inside a void; border vertices sit on the circles.
  std::vector<int> onBorder(o.voids.size(), 0);
  for (const auto& v : m.vertices) {
    EXPECT_EQ(v.z(), 0.0);
    for (std::size_t k = 0; k < o.voids.size(); ++k) {
      const double r = std::hypot(v.x() - o.voids[k].centreX, v.y() - o.voids[k].centreY);
      EXPECT_GE(r, o.voids[k].radius - 1e-9);
      if (r < o.voids[k].radius + 1e-9) ++onBorder[k];
    }
  }
  for (std::size_t k = 0; k < o.voids.size(); ++k) {
    // Round borders: the chord sag r (1 - cos(pi / n)) stays below 0.02 mm.
    const double n = onBorder[k];
    EXPECT_LT(o.voids[k].radius * (1 - std::cos(kPi / n)), 0.02)
        << "void " << k << " has " << n << " vertices";
  }
}

TEST(PlateWithVoids, VoidsAreApartFromEachOtherAndFromTheRim) {
  const PlateWithVoidsOptions o;
  for (std::size_t a = 0; a < o.voids.size(); ++a) {
    const auto& v = o.voids[a];
    EXPECT_GE(o.width / 2 - std::abs(v.centreX) - v.radius, 25.0);
    EXPECT_GE(o.height / 2 - std::abs(v.centreY) - v.radius, 25.0);
    for (std::size_t b = a + 1; b < o.voids.size(); ++b) {
      const auto& w = o.voids[b];
      EXPECT_GE(std::hypot(v.centreX - w.centreX, v.centreY - w.centreY) - v.radius - w.radius, 25.0);
    }
  }
}

TEST(PlateWithVoids, RejectsAVoidOverTheRim) {
  PlateWithVoidsOptions o;
  o.voids = {{140, 0, 20}};
  EXPECT_THROW(plateWithVoids(o), ParameterError);
  o.voids = {{0, 0, 20}, {30, 0, 5}};
  EXPECT_THROW(plateWithVoids(o), ParameterError);
}

TEST(PlateWithCutout, IsAUShape) {
  const TriangleMesh& m = piece("plate_with_cutout");
  EXPECT_NEAR(surfaceArea(m), 300.0 * 300.0 - 100.0 * 180.0, 1e-6);
  EXPECT_EQ(boundaryLoops(m), 1u);
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    EXPECT_GT(faceNormal(m, f).z(), 0.999);
    const Eigen::Vector3d c = centroid(m, f);
    EXPECT_FALSE(std::abs(c.x()) < 50 && c.y() > -30) << "face inside the notch";
  }
  // The notch reaches within 120 mm of the far edge: the arms' tips (x = +-100, y = 140) have no straight
  // path between them on the surface.
  const Aabb box = boundingBox(m);
  EXPECT_NEAR(box.extent().x(), 300, 1e-9);
  EXPECT_NEAR(box.extent().y(), 300, 1e-9);
}

TEST(Aerofoil, VerticesLieOnTheProfileAndNormalsPointUp) {
  const TriangleMesh& m = piece("aerofoil");
  const AerofoilOptions o = aerofoilSegmentOptions();
  for (const auto& v : m.vertices) {
    ASSERT_GE(v.x(), 0.1 * o.chord - 1e-9);
    ASSERT_LE(v.x(), 0.9 * o.chord + 1e-9);
    EXPECT_NEAR(v.z(), nacaHalfThickness(o, v.x()), 1e-9);
    EXPECT_LE(std::abs(v.y()), o.span / 2 + 1e-9);
  }
  for (std::size_t f = 0; f < m.faces.size(); ++f) EXPECT_GT(faceNormal(m, f).z(), 0.9);
  EXPECT_EQ(boundaryLoops(m), 1u);
  const Aabb box = boundingBox(m);
  EXPECT_NEAR(box.extent().y(), 300, 1e-9);
  // NACA 0012: maximum half thickness 6 % of the chord at x = 0.3c.
  EXPECT_NEAR(box.max.z(), 0.06 * o.chord, 0.01 * o.chord * 0.06);
}

// kappaMax against an independent estimate: circles through three consecutive mesh vertices along x.
double profileCurvatureFromMesh(const TriangleMesh& m, double y) {
  std::vector<Eigen::Vector2d> row;
  for (const auto& v : m.vertices)
    if (std::abs(v.y() - y) < 1e-9) row.emplace_back(v.x(), v.z());
  std::sort(row.begin(), row.end(), [](const auto& a, const auto& b) { return a.x() < b.x(); });
  double kappa = 0;
  for (std::size_t k = 1; k + 1 < row.size(); ++k) {
    const Eigen::Vector2d a = row[k - 1], b = row[k], c = row[k + 1];
    const double cross = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    kappa = std::max(kappa, 2 * std::abs(cross) / ((b - a).norm() * (c - b).norm() * (c - a).norm()));
  }
  return kappa;
}

TEST(Aerofoil, KappaMaxMatchesTheMeshesProfile) {
  const double kappa = pieceInfo("aerofoil").kappaMax;
  // The curvature falls quickly behind the leading edge, so sample a narrow strip finely.
  AerofoilOptions fine = aerofoilSegmentOptions();
  fine.spacing = 0.25;
  fine.span = 1;
  EXPECT_NEAR(profileCurvatureFromMesh(aerofoilSegment(fine), 0.0), kappa, 0.01 * kappa);
  // On the piece itself (2 mm stations) the estimate stays below the maximum.
  const double coarse = profileCurvatureFromMesh(piece("aerofoil"), 0.0);
  EXPECT_LE(coarse, kappa * 1.001);
  EXPECT_GE(coarse, kappa * 0.9);
  // Largest at the front of the kept range, with a radius of tens of mm: 3 mm steps are fine.
  EXPECT_GT(kappa, 1.0 / 400);
  EXPECT_LT(kappa, 1.0 / 30);
}

TEST(DoublyCurvedAerofoil, IsTheProfileBentSpanwise) {
  const TriangleMesh& m = piece("doubly_curved_aerofoil");
  const AerofoilOptions o = doublyCurvedAerofoilOptions();
  ASSERT_GT(o.bendRadius, 0);
  for (const auto& v : m.vertices) {
    // Distance from the bend axis (the line y = 0, z = -bendRadius) is bendRadius + half thickness.
    const double rho = std::hypot(v.y(), v.z() + o.bendRadius);
    EXPECT_NEAR(rho, o.bendRadius + nacaHalfThickness(o, v.x()), 1e-9);
  }
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    // Outward from the bend axis.
    const Eigen::Vector3d c = centroid(m, f);
    EXPECT_GT(faceNormal(m, f).dot(Eigen::Vector3d(0, c.y(), c.z() + o.bendRadius).normalized()), 0.9);
  }
  EXPECT_EQ(boundaryLoops(m), 1u);
  const double kappa = pieceInfo("doubly_curved_aerofoil").kappaMax;
  EXPECT_GE(kappa, profileCurvatureFromMesh(m, 0.0) * 0.98);
  EXPECT_GE(kappa, 1.0 / (o.bendRadius + 0.06 * o.chord));
  EXPECT_GT(kappa, aerofoilKappaMax(aerofoilSegmentOptions()));  // shorter chord and a bend
}

TEST(PipeWithHole, IsACylinderFacingOutwardsWithOneHole) {
  const TriangleMesh& m = piece("pipe_with_hole");
  const PipeWithHoleOptions o;
  for (const auto& v : m.vertices) {
    EXPECT_NEAR(std::hypot(v.y(), v.z()), o.radius, 1e-9);
    EXPECT_LE(std::abs(v.x()), o.length / 2 + 1e-9);
    // Nothing of the wall where the hole is.
    if (v.z() > 0) {
      EXPECT_GE(std::hypot(v.x(), v.y()), o.holeRadius - 1e-9);
    }
  }
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const Eigen::Vector3d c = centroid(m, f);
    EXPECT_GT(faceNormal(m, f).dot(Eigen::Vector3d(0, c.y(), c.z()).normalized()), 0.99);
  }
  EXPECT_EQ(boundaryLoops(m), 3u);  // two open ends and the hole
  EXPECT_LT(maxChordSag(m, [&](const Eigen::Vector3d& p) { return std::hypot(p.y(), p.z()) - o.radius; }),
            0.02);
}

TEST(PipeWithHole, AreaIsTheWallMinusTheHole) {
  const PipeWithHoleOptions o;
  const double R = o.radius, a = o.holeRadius;
  // Area of the wall inside the hole: integral over the disc x^2 + y^2 < a^2 of R / sqrt(R^2 - y^2),
  // with y = a sin t (Simpson's rule).
  constexpr int kN = 2000;
  double holeArea = 0;
  for (int k = 0; k <= kN; ++k) {
    const double t = -kPi / 2 + kPi * k / kN;
    const double f =
        2 * a * a * std::cos(t) * std::cos(t) * R / std::sqrt(R * R - a * a * std::sin(t) * std::sin(t));
    holeArea += f * (k == 0 || k == kN ? 1 : (k % 2 ? 4 : 2));
  }
  holeArea *= kPi / kN / 3;
  EXPECT_GT(holeArea, kPi * a * a);
  const double expected = 2 * kPi * R * o.length - holeArea;
  EXPECT_NEAR(surfaceArea(piece("pipe_with_hole")), expected, 5e-4 * expected);
}

TEST(Sphere, IsClosedFacesOutwardsAndLiesOnTheSphere) {
  const TriangleMesh& m = piece("sphere");
  constexpr double R = 150;
  EXPECT_TRUE(boundaryEdges(m).empty());
  for (const auto& v : m.vertices) EXPECT_NEAR(v.norm(), R, 1e-9);
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    EXPECT_GT(faceNormal(m, f).dot(centroid(m, f).normalized()), 0.99);
  EXPECT_NEAR(surfaceArea(m), 4 * kPi * R * R, 1e-4 * 4 * kPi * R * R);
  EXPECT_LT(maxChordSag(m, [&](const Eigen::Vector3d& p) { return p.norm() - R; }), 0.02);
  // Euler characteristic of a sphere.
  EXPECT_EQ(static_cast<long>(m.vertices.size()) - static_cast<long>(m.faces.size() * 3 / 2) +
                static_cast<long>(m.faces.size()),
            2);
}

TEST(Bowl, IsTheLowerHemisphereFacingItsCentre) {
  const TriangleMesh& m = piece("bowl");
  constexpr double R = 150;
  for (const auto& v : m.vertices) {
    EXPECT_NEAR(v.norm(), R, 1e-9);
    EXPECT_LE(v.z(), 0.0);
  }
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    EXPECT_GT(faceNormal(m, f).dot(-centroid(m, f).normalized()), 0.99);
  EXPECT_NEAR(surfaceArea(m), 2 * kPi * R * R, 1e-4 * 2 * kPi * R * R);
  EXPECT_LT(maxChordSag(m, [&](const Eigen::Vector3d& p) { return p.norm() - R; }), 0.02);
  EXPECT_EQ(boundaryLoops(m), 1u);
  // The rim is a clean circle at z = 0, finely sampled.
  const auto rim = boundaryEdges(m);
  for (const auto& e : rim)
    for (auto i : e) EXPECT_EQ(m.vertices[i].z(), 0.0);
  EXPECT_LT(R * (1 - std::cos(kPi / static_cast<double>(rim.size()))), 0.01);
  for (const auto& e : boundaryEdges(m)) EXPECT_LT((m.vertices[e[0]] - m.vertices[e[1]]).norm(), 3.0);
  EXPECT_LE(longestEdge(m), 3.2);
}

TEST(Saddle, LiesOnTheGraphAndFacesUp) {
  const TriangleMesh& m = piece("saddle");
  constexpr double R = 150, half = 100;
  for (const auto& v : m.vertices) {
    EXPECT_NEAR(v.z(), (v.x() * v.x() - v.y() * v.y()) / (2 * R), 1e-9);
    EXPECT_LE(std::max(std::abs(v.x()), std::abs(v.y())), half + 1e-9);
  }
  for (std::size_t f = 0; f < m.faces.size(); ++f) EXPECT_GT(faceNormal(m, f).z(), 0.5);
  EXPECT_EQ(boundaryLoops(m), 1u);
  // Area of the graph: integral of sqrt(1 + (x/R)^2 + (y/R)^2) over the square (midpoint rule).
  constexpr int kN = 400;
  double area = 0;
  const double h = 2 * half / kN;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) {
      const double x = -half + (i + 0.5) * h, y = -half + (j + 0.5) * h;
      area += std::sqrt(1 + (x * x + y * y) / (R * R)) * h * h;
    }
  EXPECT_NEAR(surfaceArea(m), area, 1e-4 * area);
  EXPECT_DOUBLE_EQ(pieceInfo("saddle").kappaMax, 1.0 / R);
}

TEST(Torus, IsClosedFacesOutwardsAndLiesOnTheTorus) {
  const TriangleMesh& m = piece("torus");
  constexpr double R = 150, r = 60;
  auto tubeOffset = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return Eigen::Vector3d(p.x(), p.y(), 0).normalized() * R;
  };
  EXPECT_TRUE(boundaryEdges(m).empty());
  for (const auto& v : m.vertices) EXPECT_NEAR((v - tubeOffset(v)).norm(), r, 1e-9);
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const Eigen::Vector3d c = centroid(m, f);
    EXPECT_GT(faceNormal(m, f).dot((c - tubeOffset(c)).normalized()), 0.99);
  }
  EXPECT_NEAR(surfaceArea(m), 4 * kPi * kPi * R * r, 1e-4 * 4 * kPi * kPi * R * r);
  EXPECT_LT(maxChordSag(m, [&](const Eigen::Vector3d& p) { return (p - tubeOffset(p)).norm() - r; }), 0.02);
  // Euler characteristic of a torus.
  EXPECT_EQ(static_cast<long>(m.vertices.size()) - static_cast<long>(m.faces.size() * 3 / 2) +
                static_cast<long>(m.faces.size()),
            0);
  EXPECT_DOUBLE_EQ(pieceInfo("torus").kappaMax, 1.0 / r);
}

#ifdef CSFA_CLI_PATH
// The `csfa mesh` subcommand: a listing on stdout, and exit code 2 for an unknown piece.
TEST(MeshCommand, ListsEveryPieceAndRejectsUnknownNames) {
  const std::string cli = CSFA_CLI_PATH;
  const std::string out = ::testing::TempDir() + "csfa_mesh_list.txt";
  ASSERT_EQ(std::system((cli + " mesh --list > " + out).c_str()), 0);
  std::FILE* file = std::fopen(out.c_str(), "r");
  ASSERT_NE(file, nullptr);
  std::string text;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, file)) > 0;) text.append(buffer, n);
  std::fclose(file);
  for (const auto& name : pieceNames()) EXPECT_NE(text.find(name), std::string::npos) << name;

  const std::string stl = ::testing::TempDir() + "csfa_mesh_teapot.stl";
  std::remove(stl.c_str());
  const int status = std::system((cli + " mesh teapot --out " + stl + " 2>/dev/null").c_str());
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_EQ(std::fopen(stl.c_str(), "r"), nullptr) << "no output file on failure";
}
#endif

// --- creased pieces ----------------------------------------------------------------------------------

// Signed angles (degrees, + concave, - convex, rounded to 0.1) between the normals of neighbouring faces
// wherever they turn by more than `minDeg`: the mesh's creases as the sensor side sees them.
std::set<double> creaseAngles(const TriangleMesh& m, double minDeg) {
  std::map<std::array<std::uint32_t, 2>, std::vector<std::size_t>> faces;
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = m.faces[f][k], b = m.faces[f][(k + 1) % 3];
      faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  std::set<double> angles;
  for (const auto& [edge, fs] : faces) {
    if (fs.size() != 2) continue;
    const Eigen::Vector3d n1 = faceNormal(m, fs[0]), n2 = faceNormal(m, fs[1]);
    const double deg = std::acos(std::clamp(n1.dot(n2), -1.0, 1.0)) * 180 / kPi;
    if (deg < minDeg) continue;
    // The far vertex of the second face on the sensor side of the first: the surface turns towards
    // the sensor (concave).
    std::uint32_t far = 0;
    for (auto v : m.faces[fs[1]])
      if (v != edge[0] && v != edge[1]) far = v;
    const double side = (m.vertices[far] - m.vertices[edge[0]]).dot(n1);
    angles.insert(std::round((side > 0 ? deg : -deg) * 10) / 10);
  }
  return angles;
}

std::set<double> bendsOf(const ExtrudedProfileOptions& o) {
  std::set<double> bends;
  for (std::size_t i = 0; i + 1 < o.segments.size(); ++i) bends.insert(o.segments[i].bendDeg);
  return bends;
}

struct ProfilePiece {
  std::string name;
  ExtrudedProfileOptions options;
};

class CreasedProfile : public ::testing::TestWithParam<int> {
 protected:
  static ProfilePiece at(int k) {
    const ProfilePiece all[] = {{"l_bracket", lBracketOptions()},
                                {"stiffened_panel", stiffenedPanelOptions()},
                                {"creases", creasesOptions()}};
    return all[k];
  }
};

TEST_P(CreasedProfile, AreaIsProfileLengthTimesSpanAndCreasesAreTheListedBends) {
  const ProfilePiece p = at(GetParam());
  const TriangleMesh& m = piece(p.name);
  EXPECT_NEAR(surfaceArea(m), profileLength(p.options.segments) * p.options.span, 1e-6 * surfaceArea(m));
  EXPECT_EQ(boundaryLoops(m), 1u);
  EXPECT_EQ(creaseAngles(m, 1.0), bendsOf(p.options)) << p.name;
  // Every vertex on the extrusion of the profile: y within the span, and the rows repeat exactly.
  for (const auto& v : m.vertices) EXPECT_LE(std::abs(v.y()), p.options.span / 2 + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(TestPieces, CreasedProfile, ::testing::Values(0, 1, 2));

// `creased` (which makes the main job scan a piece online with crease retries) is set exactly on the
// pieces whose mesh has an edge where the surface turns by 30 degrees or more.
TEST(CreasedPieces, TheCreasedFlagMarksExactlyThePiecesWithSharpCreases) {
  for (const PieceInfo& info : pieces())
    EXPECT_EQ(info.creased, !creaseAngles(piece(info.name), 30.0).empty()) << info.name;
}

TEST(CreasedPieces, CreasesPieceSpansConvex30To150AndConcave30To90) {
  const std::set<double> bends = bendsOf(creasesOptions());
  for (double b : {30.0, 60.0, 90.0}) EXPECT_TRUE(bends.count(b)) << "concave " << b;
  for (double b : {-30.0, -60.0, -90.0, -120.0, -150.0}) EXPECT_TRUE(bends.count(b)) << "convex " << b;
  EXPECT_LE(*bends.rbegin(), 90.0) << "a concave bend past 90 degrees hides a face from the sensor";
}

TEST(CreasedPieces, LBracketFacesFaceTheScannedSide) {
  const TriangleMesh& m = piece("l_bracket");
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const Eigen::Vector3d c = centroid(m, f), n = faceNormal(m, f);
    if (c.x() < 119.9) {
      EXPECT_GT(n.z(), 0.999) << "base";
    }
    if (c.x() > 120.1) {
      EXPECT_GT(n.z(), 0.999) << "flange";
    }
    if (std::abs(c.x() - 120) < 1e-6) {
      EXPECT_LT(n.x(), -0.999) << "web faces the base";
    }
  }
}

TEST(CreasedPieces, ProfileFilletsTrimTheRunsAndKeepTheCorner) {
  ExtrudedProfileOptions o{{{50, 90, 10}, {50, 0, 0}}, 20, 1};
  const double trim = 10;                                                        // r tan(45 deg)
  EXPECT_NEAR(profileLength(o.segments), 100 - 2 * trim + 10 * kPi / 2, 1e-12);  // one corner
  const TriangleMesh m = extrudedProfile(o);
  // The arc's vertices lie on the circle about (40, 10) in the x-z plane, radius 10.
  for (const auto& v : m.vertices)
    if (v.x() > 40 + 1e-9 && v.z() < 10 - 1e-9) {
      EXPECT_NEAR(std::hypot(v.x() - 40, v.z() - 10), 10, 1e-9);
    }
  EXPECT_TRUE(creaseAngles(m, 30).empty()) << "a fillet leaves no crease";
  o.segments[0].length = 15;  // shorter than its trim plus the start
  EXPECT_NO_THROW(extrudedProfile(o));
  o.segments[0].length = 9;
  EXPECT_THROW(extrudedProfile(o), ParameterError);
  o.segments[0] = {50, 180, 0};
  EXPECT_THROW(extrudedProfile(o), ParameterError);
  EXPECT_THROW(extrudedProfile({{}, 10, 1}), ParameterError);
}

TEST(CreasedPieces, FilletedBoxAreaAndCreases) {
  const FilletedBoxOptions o;
  const TriangleMesh& m = piece("filleted_box");
  double perimeter = 2 * (o.length + o.width), top = o.length * o.width;
  for (double r : o.radii) {
    perimeter -= r * (2 - kPi / 2);
    top -= r * r * (1 - kPi / 4);
  }
  // Inscribed arcs (chord sag under 0.01 mm) lose well under 0.1 % of the area.
  EXPECT_NEAR(surfaceArea(m), perimeter * o.height + top, 1e-3 * surfaceArea(m));
  EXPECT_LT(surfaceArea(m), perimeter * o.height + top);
  EXPECT_EQ(boundaryLoops(m), 1u) << "open at the bottom only";
  // The sharp creases: the top edge and the unfilleted vertical edge, both convex 90 degrees.
  EXPECT_EQ(creaseAngles(m, 30), (std::set<double>{-90.0}));
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const Eigen::Vector3d c = centroid(m, f), n = faceNormal(m, f);
    if (c.z() > o.height - 1e-9) {
      EXPECT_GT(n.z(), 0.999);
    } else
      EXPECT_GT(n.dot(Eigen::Vector3d(c.x(), c.y(), 0).normalized()), 0.0) << "walls face outwards";
  }
  // The fillets: wall vertices near the (-x, -y) corner lie on the circle of radius 15 about its centre.
  const Eigen::Vector2d centre(-o.length / 2 + o.radii[3], -o.width / 2 + o.radii[3]);
  for (const auto& v : m.vertices)
    if (v.z() < o.height - 1e-9 && v.x() < centre.x() - 1e-9 && v.y() < centre.y() - 1e-9) {
      EXPECT_NEAR((Eigen::Vector2d(v.x(), v.y()) - centre).norm(), o.radii[3], 1e-9);
    }
  FilletedBoxOptions bad;
  bad.radii[1] = 40;
  EXPECT_THROW(filletedBox(bad), ParameterError);
}

}  // namespace
}  // namespace csfa::meshes
