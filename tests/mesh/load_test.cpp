// loadMesh / validateMesh / writeStl on real files: every defect the loader promises to report is
// written to disk and must come back as a one-line MeshError naming the file and the defect.
#include "csfa/mesh/load.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "csfa/error.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

namespace fs = std::filesystem;

// A flat (nx by ny)-cell grid of spacing h in z = 0, normals +z: (nx+1)(ny+1) vertices, 2 nx ny faces.
TriangleMesh grid(int nx, int ny, double h) {
  return testing::heightField(nx, ny, h, {0, 0}, [](double, double) { return 0.0; });
}

// True when every vertex is reachable from vertex 0 through shared faces.
bool isConnected(const TriangleMesh& mesh) {
  std::vector<std::uint32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  const std::function<std::uint32_t(std::uint32_t)> root = [&](std::uint32_t v) {
    return parent[v] == v ? v : parent[v] = root(parent[v]);
  };
  for (const auto& t : mesh.faces) {
    parent[root(t[1])] = root(t[0]);
    parent[root(t[2])] = root(t[0]);
  }
  for (std::uint32_t v = 0; v < mesh.vertices.size(); ++v)
    if (root(v) != root(0)) return false;
  return true;
}

// Binary STL facets written byte by byte, so that tests can put NaN or any other value in a file.
void writeRawBinaryStl(const fs::path& path, const std::vector<std::array<float, 9>>& facets) {
  std::ofstream out(path, std::ios::binary);
  const std::string header(80, 'x');
  out.write(header.data(), 80);
  const auto count = static_cast<std::uint32_t>(facets.size());
  out.write(reinterpret_cast<const char*>(&count), 4);  // little-endian host assumed in tests
  for (const auto& facet : facets) {
    const float normal[3] = {0, 0, 1};
    out.write(reinterpret_cast<const char*>(normal), sizeof normal);
    out.write(reinterpret_cast<const char*>(facet.data()), sizeof(float) * 9);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
}

// ASCII STL: one facet per vertex triple.
std::string asciiStl(const std::vector<std::array<std::string, 3>>& facets) {
  std::string text = "solid test\n";
  for (const auto& f : facets) {
    text += " facet normal 0 0 1\n  outer loop\n";
    for (const auto& v : f) text += "   vertex " + v + "\n";
    text += "  endloop\n endfacet\n";
  }
  return text + "endsolid test\n";
}

std::string plyHeader(int vertices, int faces) {
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(faces) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

class MeshLoad : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device entropy;
    dir_ = fs::temp_directory_path() /
           ("csfa-mesh-" + std::string(info->name()) + "-" + std::to_string(entropy()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ignored);
    fs::remove_all(dir_, ignored);
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  // Expects loadMesh(path) to throw a one-line MeshError naming the file and containing every part.
  static void expectLoadError(const fs::path& path, std::initializer_list<std::string> parts,
                              const LoadOptions& options = {}) {
    try {
      loadMesh(path, options);
      ADD_FAILURE() << path << " loaded without error";
    } catch (const MeshError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      for (const auto& part : parts) EXPECT_NE(message.find(part), std::string::npos) << message;
    }
  }

  fs::path dir_;
};

// ----- formats and welding -----

TEST_F(MeshLoad, BinaryStlGridWeldsIntoOneConnectedMesh) {
  const TriangleMesh original = grid(12, 7, 2.5);
  const fs::path path = dir_ / "grid.stl";
  writeStl(original, path);
  const LoadResult loaded = loadMesh(path);
  EXPECT_EQ(loaded.inputVertices, 3 * original.faces.size());  // STL stores every corner separately
  EXPECT_EQ(loaded.mesh.vertices.size(), original.vertices.size());
  EXPECT_EQ(loaded.mesh.faces.size(), original.faces.size());
  EXPECT_EQ(loaded.droppedDegenerateFaces, 0u);
  EXPECT_TRUE(isConnected(loaded.mesh));
  EXPECT_EQ(boundaryEdges(loaded.mesh).size(), 2u * (12 + 7));
  EXPECT_NEAR(surfaceArea(loaded.mesh), surfaceArea(original), 1e-9);
  for (std::size_t f = 0; f < loaded.mesh.faces.size(); ++f)
    EXPECT_GT(faceNormal(loaded.mesh, f).z(), 0.99) << "orientation lost on face " << f;
}

TEST_F(MeshLoad, WriteStlIsDeterministicBinaryWithFaceNormals) {
  TriangleMesh mesh = grid(3, 2, 1.0);
  mesh.vertices[5].z() = 0.4;  // a non-flat vertex gives non-trivial normals
  const fs::path a = dir_ / "a.stl", b = dir_ / "b.stl";
  writeStl(mesh, a);
  writeStl(mesh, b);
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  const std::string bytesA{std::istreambuf_iterator<char>(fa), {}};
  const std::string bytesB{std::istreambuf_iterator<char>(fb), {}};
  EXPECT_EQ(bytesA, bytesB);
  ASSERT_EQ(bytesA.size(), 84 + 50 * mesh.faces.size());
  EXPECT_NE(bytesA.rfind("solid", 0), 0u) << "a binary STL header must not start with 'solid'";
  std::uint32_t count = 0;
  std::memcpy(&count, bytesA.data() + 80, 4);
  EXPECT_EQ(count, mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    float normal[3];
    std::memcpy(normal, bytesA.data() + 84 + 50 * f, sizeof normal);
    const Eigen::Vector3d expected = faceNormal(mesh, f);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(normal[k], static_cast<float>(expected[k]));
  }
}

TEST_F(MeshLoad, EveryFormatGivesTheSameUnitSquare) {
  const std::vector<fs::path> files = {
      write("square_ascii.stl", asciiStl({{"0 0 0", "1 0 0", "1 1 0"}, {"0 0 0", "1 1 0", "0 1 0"}})),
      write("square.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"),  // a quad, triangulated
      write("square.ply", plyHeader(4, 1) + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n"),
      write("square.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"),
      write("SQUARE.STL", asciiStl({{"0 0 0", "1 0 0", "1 1 0"}, {"0 0 0", "1 1 0", "0 1 0"}})),
  };
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    const LoadResult loaded = loadMesh(file);
    EXPECT_EQ(loaded.mesh.vertices.size(), 4u);
    EXPECT_EQ(loaded.mesh.faces.size(), 2u);
    EXPECT_DOUBLE_EQ(surfaceArea(loaded.mesh), 1.0);
    EXPECT_EQ(boundaryEdges(loaded.mesh).size(), 4u);
    for (std::size_t f = 0; f < 2; ++f)
      EXPECT_TRUE(faceNormal(loaded.mesh, f).isApprox(Eigen::Vector3d::UnitZ()));
  }
}

TEST_F(MeshLoad, ObjMeshesOfSeveralObjectsAreMerged) {
  const fs::path path = write("two.obj",
                              "o first\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
                              "o second\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 4 5 6\n");
  const LoadResult loaded = loadMesh(path);
  EXPECT_EQ(loaded.mesh.faces.size(), 2u);
  EXPECT_EQ(loaded.mesh.vertices.size(), 4u);  // welded across the two objects
  EXPECT_TRUE(isConnected(loaded.mesh));
}

// ----- scale -----

TEST_F(MeshLoad, ScaleMultipliesCoordinates) {
  const fs::path path = dir_ / "grid.stl";
  writeStl(grid(4, 3, 1.0), path);
  const LoadResult loaded = loadMesh(path, {.scale = 25.4});
  const Aabb box = boundingBox(loaded.mesh);
  EXPECT_TRUE(box.min.isApprox(Eigen::Vector3d::Zero()));
  EXPECT_TRUE(box.max.isApprox(Eigen::Vector3d(4 * 25.4, 3 * 25.4, 0)));
  EXPECT_NEAR(surfaceArea(loaded.mesh), 12 * 25.4 * 25.4, 1e-9);
  EXPECT_EQ(loaded.mesh.vertices.size(), 20u);
}

TEST_F(MeshLoad, InvalidScaleIsAParameterErrorNamingTheOption) {
  const fs::path path = dir_ / "grid.stl";
  writeStl(grid(1, 1, 1.0), path);
  for (const double scale :
       {0.0, -2.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    try {
      loadMesh(path, {.scale = scale});
      ADD_FAILURE() << "scale " << scale << " accepted";
    } catch (const ParameterError& e) {
      EXPECT_EQ(e.option(), "scale") << e.what();  // the CLI shows it as --scale, Python as scale
    }
  }
}

TEST_F(MeshLoad, ScaleThatOverflowsIsReported) {
  const fs::path path = dir_ / "big.stl";
  writeRawBinaryStl(path, {{0, 0, 0, 1e38f, 0, 0, 0, 1e38f, 0}});
  EXPECT_NO_THROW(loadMesh(path));  // fine without the scale
  expectLoadError(path, {"non-finite coordinates after --scale 1e+300"}, {.scale = 1e300});
  // Finite, but too large for an area: named as such, not as faces of zero area.
  expectLoadError(path, {"coordinates up to 1e+238 mm", "another unit"}, {.scale = 1e200});
}

// ----- the file itself -----

TEST_F(MeshLoad, MissingFile) { expectLoadError(dir_ / "absent.stl", {"no such file"}); }

TEST_F(MeshLoad, DirectoryIsUnreadable) {
  fs::create_directories(dir_ / "folder.stl");
  expectLoadError(dir_ / "folder.stl", {"cannot be read", "directory"});
}

TEST_F(MeshLoad, FileWithoutReadPermissionIsUnreadable) {
  const fs::path path = dir_ / "locked.stl";
  writeStl(grid(1, 1, 1.0), path);
  fs::permissions(path, fs::perms::none);
  if (std::ifstream(path).is_open()) GTEST_SKIP() << "running with privileges that ignore permissions";
  expectLoadError(path, {"cannot be read"});
}

TEST_F(MeshLoad, UnknownExtension) {
  const fs::path path = write("points.xyz", "0 0 0\n1 0 0\n0 1 0\n");
  expectLoadError(path, {"unknown mesh format '.xyz' (expected STL, OBJ, PLY or OFF)"});
  expectLoadError(write("noextension", "v 0 0 0\n"), {"unknown mesh format ''"});
}

// ----- parse failures (assimp's own errors and the ones it only logs) -----

TEST_F(MeshLoad, GarbageStlIsAParseFailure) {
  expectLoadError(write("garbage.stl", "this is not a mesh\n"), {"cannot parse"});
}

TEST_F(MeshLoad, TruncatedBinaryStlIsAParseFailure) {
  const fs::path path = dir_ / "truncated.stl";
  writeStl(grid(2, 2, 1.0), path);
  fs::resize_file(path, fs::file_size(path) - 20);
  expectLoadError(path, {"cannot parse"});
}

TEST_F(MeshLoad, TruncatedPlyIsAParseFailure) {
  // assimp leaves the missing faces empty and triangulating them would abort: caught before assimp.
  // (Padded, so that the header's counts fit the file's size.)
  expectLoadError(write("truncated.ply", plyHeader(4, 2) + "0 0 0\n1 0 0\n0 1 0\n" + std::string(16, ' ')),
                  {"cannot parse", "truncated", "declares 6 records"});
  expectLoadError(write("short.ply", plyHeader(4, 2) + "0 0 0\n1 0 0\n0 1 0\n"),
                  {"cannot parse", "claims 4 vertex records", "can hold"});
}

TEST_F(MeshLoad, PlyIndexOutOfRangeIsAParseFailure) {
  // assimp passes the index through unchecked.
  expectLoadError(write("index.ply", plyHeader(3, 1) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n"),
                  {"cannot parse", "references vertex 9"});
}

TEST_F(MeshLoad, OffIndexOutOfRangeIsAParseFailure) {
  // assimp only logs this and clamps the index to the last vertex.
  expectLoadError(write("index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
                  {"cannot parse", "out of range"});
}

TEST_F(MeshLoad, OffWithTooFewFacesIsAParseFailure) {
  expectLoadError(write("short.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n"),
                  {"cannot parse", "number of faces"});
}

TEST_F(MeshLoad, ObjIndexOutOfRangeIsAParseFailure) {
  expectLoadError(write("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"), {"cannot parse"});
}

TEST_F(MeshLoad, AsciiStlWithBadNumberIsAParseFailure) {
  expectLoadError(write("number.stl", asciiStl({{"0 0 0", "1 0 0", "0 abc 0"}})), {"cannot parse"});
}

TEST_F(MeshLoad, ParseFailureMessageIsOneLine) {
  // assimp's message for this file quotes the rest of the file, newlines included.
  expectLoadError(write("lines.stl", asciiStl({{"0 0 0", "1 0 0", "0 abc 0"}, {"1 1 1", "2 2 2", "3 3 3"}})),
                  {"cannot parse"});
}

// ----- content -----

TEST_F(MeshLoad, ObjWithoutFaces) {
  expectLoadError(write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), {"no faces"});
}

TEST_F(MeshLoad, NonFiniteCoordinatesInEveryFormat) {
  std::vector<fs::path> files = {
      write("nan_ascii.stl", asciiStl({{"0 0 0", "1 0 0", "nan 1 0"}})),
      write("inf_ascii.stl", asciiStl({{"0 0 0", "1 0 0", "0 -inf 0"}})),
      write("overflow_ascii.stl", asciiStl({{"0 0 0", "1 0 0", "0 1e400 0"}})),
      write("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n"),
      write("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 inf\nf 1 2 3\n"),
      write("nan.ply", plyHeader(3, 1) + "0 0 0\n1 0 0\nnan 1 0\n3 0 1 2\n"),
      write("nan.off", "OFF\n3 1 0\n0 0 0\n1 0 0\nNaN 1 0\n3 0 1 2\n"),
  };
  files.push_back(dir_ / "nan_binary.stl");
  writeRawBinaryStl(files.back(), {{0, 0, 0, 1, 0, 0, std::numeric_limits<float>::quiet_NaN(), 1, 0}});
  files.push_back(dir_ / "inf_binary.stl");
  writeRawBinaryStl(files.back(), {{0, 0, 0, 1, 0, 0, 0, std::numeric_limits<float>::infinity(), 0},
                                   {0, 0, 0, 1, 1, 0, 0, 1, 0}});
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    expectLoadError(file, {"non-finite coordinates"});
  }
}

TEST_F(MeshLoad, NonFiniteMessageShowsTheVertexAsWritten) {
  expectLoadError(write("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n"),
                  {"at 1 vertex, e.g. (nan, 1, 0)"});
}

TEST_F(MeshLoad, NonManifoldEdgeInObj) {
  // Three triangles on the edge (0,0,0)-(1,0,0).
  expectLoadError(
      write("fan.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n"),
      {"1 non-manifold edge", "(0, 0, 0)-(1, 0, 0)", "shared by 3 faces"});
}

TEST_F(MeshLoad, NonManifoldEdgeInStlIsFoundAfterWelding) {
  expectLoadError(
      write(
          "fan.stl",
          asciiStl({{"0 0 0", "1 0 0", "0 1 0"}, {"1 0 0", "0 0 0", "0 -1 0"}, {"0 0 0", "1 0 0", "0 0 1"}})),
      {"1 non-manifold edge", "(0, 0, 0)-(1, 0, 0)"});
}

TEST_F(MeshLoad, NonManifoldEdgesAreCounted) {
  // Two separate fans of three faces each.
  expectLoadError(write("fans.off",
                        "OFF\n8 6 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n"
                        "5 5 5\n5 6 5\n6 5 5\n"
                        "3 0 1 2\n3 1 0 3\n3 0 1 4\n3 0 5 6\n3 5 0 7\n3 0 5 2\n"),
                  {"2 non-manifold edges"});
}

TEST_F(MeshLoad, OnlyDegenerateFaces) {
  expectLoadError(write("line.stl", asciiStl({{"0 0 0", "1 0 0", "2 0 0"}, {"0 0 0", "0 0 0", "0 1 0"}})),
                  {"only degenerate faces", "2 faces"});
}

TEST_F(MeshLoad, DegenerateFacesAmongGoodOnesAreDroppedAndCounted) {
  // A unit square, one collinear face on vertices of its own, and one that repeats a position.
  const fs::path path = write("mixed.stl", asciiStl({{"0 0 0", "1 0 0", "1 1 0"},
                                                     {"0 0 0", "1 1 0", "0 1 0"},
                                                     {"5 0 0", "6 0 0", "7 0 0"},
                                                     {"0 0 0", "1 1 0", "0 0 0"}}));
  const LoadResult loaded = loadMesh(path);
  EXPECT_EQ(loaded.droppedDegenerateFaces, 2u);
  EXPECT_EQ(loaded.mesh.faces.size(), 2u);
  EXPECT_EQ(loaded.mesh.vertices.size(), 4u) << "vertices only the dropped faces used must go";
  EXPECT_EQ(loaded.inputVertices, 12u);
  EXPECT_DOUBLE_EQ(surfaceArea(loaded.mesh), 1.0);
}

// ----- validateMesh on in-memory meshes -----

void expectValidateError(TriangleMesh mesh, std::initializer_list<std::string> parts) {
  try {
    validateMesh(std::move(mesh), "generated part");
    ADD_FAILURE() << "mesh accepted";
  } catch (const MeshError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("generated part: ", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const auto& part : parts) EXPECT_NE(message.find(part), std::string::npos) << message;
  }
}

TEST(MeshValidate, WeldsDuplicatePositions) {
  const TriangleMesh soup{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                          {{{0, 1, 2}}, {{3, 4, 5}}}};
  const LoadResult result = validateMesh(soup, "soup");
  EXPECT_EQ(result.inputVertices, 6u);
  EXPECT_EQ(result.mesh.vertices.size(), 4u);
  EXPECT_EQ(boundaryEdges(result.mesh).size(), 4u);
}

TEST(MeshValidate, NegativeAndPositiveZeroAreOnePosition) {
  const TriangleMesh soup{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-0.0, 0, -0.0}, {1, 1, 0}, {0, 1, 0}},
                          {{{0, 1, 2}}, {{3, 4, 5}}}};
  EXPECT_EQ(validateMesh(soup, "soup").mesh.vertices.size(), 4u);
}

TEST(MeshValidate, ValidGridIsUnchanged) {
  const TriangleMesh mesh = grid(4, 4, 0.5);
  const LoadResult result = validateMesh(mesh, "grid");
  EXPECT_EQ(result.mesh.vertices, mesh.vertices);
  EXPECT_EQ(result.mesh.faces, mesh.faces);
  EXPECT_EQ(result.droppedDegenerateFaces, 0u);
}

TEST(MeshValidate, DropsDegenerateFacesAndTheirVertices) {
  TriangleMesh mesh = grid(2, 1, 1.0);
  mesh.vertices.emplace_back(9, 9, 9);
  mesh.faces.push_back({0, 1, 1});                              // repeated index
  mesh.faces.push_back({0, 1, 2});                              // collinear grid vertices
  mesh.faces.push_back({6, 6, static_cast<std::uint32_t>(6)});  // on the extra vertex only
  const LoadResult result = validateMesh(mesh, "grid");
  EXPECT_EQ(result.droppedDegenerateFaces, 3u);
  EXPECT_EQ(result.mesh.faces.size(), 4u);
  EXPECT_EQ(result.mesh.vertices.size(), 6u);
}

TEST(MeshValidate, Defects) {
  expectValidateError({}, {"no faces"});
  expectValidateError({{{0, 0, 0}, {1, 0, 0}}, {{{0, 1, 2}}}}, {"references vertex 2", "only 2 vertices"});
  expectValidateError({{{0, 0, 0}, {1, 0, 0}, {0, std::nan(""), 0}}, {{{0, 1, 2}}}},
                      {"non-finite coordinates", "vertex 2"});
  expectValidateError({{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{{0, 1, 2}}}}, {"only degenerate faces"});
  expectValidateError(
      {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}}, {{{0, 1, 2}}, {{1, 0, 3}}, {{0, 1, 4}}}},
      {"1 non-manifold edge", "(0, 0, 0)-(1, 0, 0)"});
}

// ----- hostile files -----

TEST_F(MeshLoad, InflatedHeaderCountsFailAtOnce) {
  // Regression: a 230-byte ASCII PLY claiming 2e8 vertices and faces ran past 120 s at 2.4 GB, an 83-byte
  // OFF took 26 s and 5.5 GB, a binary PLY header 10 s and 2.4 GB.
  const std::string claim = "200000000";
  std::vector<fs::path> files = {
      write("ascii.ply",
            "ply\nformat ascii 1.0\ncomment a lying header\nelement vertex " + claim +
                "\nproperty float x\nproperty float y\nproperty float z\nelement face " + claim +
                "\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
      write("binary.ply", "ply\nformat binary_little_endian 1.0\nelement vertex " + claim +
                              "\nproperty float x\nproperty float y\nproperty float z\nend_header\n" +
                              std::string(36, '\0')),
      write("counts.off", "OFF\n" + claim + " " + claim + " 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
  };
  // Binary STL whose triangle count wraps around in 32-bit size arithmetic to the file's size.
  std::string stl(80, 'x');
  const std::uint32_t triangles = 85899346;  // 84 + 50 * 85899346 = 2^32 + 88
  stl.append(reinterpret_cast<const char*>(&triangles), 4);
  stl += std::string(4, '\0');  // 88 bytes
  files.push_back(write("wrap.stl", stl));
  for (const fs::path& path : files) {
    const auto t0 = std::chrono::steady_clock::now();
    expectLoadError(path, {"claims", "can hold"});
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5) << path;
  }
}

TEST_F(MeshLoad, OffFaceWithNegativeIndexIsNamed) {
  // Regression: the face was dropped and the mesh reported as having a "degenerate" face.
  expectLoadError(write("negative.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 -1 2\n"),
                  {"face 1", "negative vertex index -1"});
}

TEST_F(MeshLoad, MalformedFilesSayWhatIsWrong) {
  // Regression: "vertex index out of range" for a bad vertex line, "Failed to determine STL storage
  // representation" for truncated and compressed STL, and a 284-character line with '?' for newlines.
  expectLoadError(write("word.obj", "v 0 0 0\nv 1 0 0\nv 1 2 abc\nf 1 2 3\n"),
                  {"line 3: malformed vertex line 'v 1 2 abc'"});
  const fs::path truncated = dir_ / "truncated.stl";
  writeStl(grid(2, 2, 1.0), truncated);
  fs::resize_file(truncated, 300);
  expectLoadError(truncated, {"claims 8 triangles", "has 300 bytes", "truncated"});
  expectLoadError(write("tiny.stl", "\x01\x02"), {"too short"});
  expectLoadError(write("packed.stl", std::string("\x1f\x8b\x08\x00", 4) + std::string(200, 'z')),
                  {"gzip-compressed"});
  const fs::path ascii =
      write("lines.stl", asciiStl({{"0 0 0", "1 0 0", "0 abc 0"}, {"1 1 1", "2 2 2", "3 3 3"}}));
  try {
    loadMesh(ascii);
    FAIL();
  } catch (const MeshError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message, ascii.string() + ": cannot parse: 'abc' is not a number");
  }
}

TEST_F(MeshLoad, OffCountsMustBeThreeIntegersAloneOnTheirLine) {
  // Regression (found by fuzz_mesh_off): assimp read the rest of the counts line as the first vertex,
  // clamped the bad face indices and crashed (SEGV) inside the importer.
  expectLoadError(write("crash.off", std::string("OFF 1 1 0 0 0 1\xe0 2\n3 1  2 1 0 0 0  255 0 255\n"
                                                 "0 1 0 0 0 0 1\xe0 2\n3 0 0 0 3\n")),
                  {"malformed OFF counts"});
  // assimp takes the next number as the edge count, here the first vertex's x.
  expectLoadError(write("two.off", "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), {"malformed OFF counts"});
  // assimp would read these lines as vertices (0, 0, 0) and drop the ten-vertex face.
  expectLoadError(write("comment.off", "OFF\n3 1 0\n0 0 0\n# a comment\n1 0 0\n0 1 0\n3 0 1 2\n"),
                  {"line 4: blank or comment line"});
  // Found by fuzz_mesh_off: lines of only '\r' or a comment after '\r' indexed an empty token list.
  expectLoadError(write("returns.off", "\n#B\r\n\n#B\r\n\r#B\r\n\r\n"), {"empty OFF file"});
  expectLoadError(write("return_line.off", "OFF\n3 1 0\n0 0 0\n\r\r\n1 0 0\n0 1 0\n3 0 1 2\n"),
                  {"line 4: blank or comment line"});
  expectLoadError(write("ten.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n10 0 1 2 0 1 2 0 1 2 0\n"),
                  {"face 0 has 10 vertices"});
  // What assimp does read the same way still loads: header comments, counts on the keyword line,
  // no keyword at all, colours after the coordinates.
  for (const std::string& text :
       {std::string("# made by hand\nOFF\n\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
        std::string("OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
        std::string("3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
        std::string("COFF\n3 1 0\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n3 0 1 2\n")}) {
    EXPECT_EQ(loadMesh(write("good.off", text)).mesh.faces.size(), 1u) << text;
  }
}

TEST_F(MeshLoad, PlyWithControlCharactersFailsAtOnce) {
  // Found by fuzz_mesh_ply: "end_header" followed by a vertical tab made assimp 5.2 read forever.
  const std::string body = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
  const std::string header = plyHeader(4, 2);
  std::string vt = header;
  vt.insert(vt.size() - 1, "\v");
  const auto t0 = std::chrono::steady_clock::now();
  expectLoadError(write("vt.ply", vt + body), {"control character in PLY header line 9"});
  expectLoadError(
      write("nul.ply", header + "0 0 0\n1 0 0\n" + std::string(1, '\0') + "1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"),
      {"control character"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5);
  EXPECT_EQ(loadMesh(write("ok.ply", header + body)).mesh.faces.size(), 2u);
}

}  // namespace
}  // namespace csfa
