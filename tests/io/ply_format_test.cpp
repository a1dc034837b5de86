#include "csfa/io/ply_format.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <random>

#include "csfa/error.h"
#include "csfa/io/scan_files.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

namespace fs = std::filesystem;

std::vector<Eigen::Vector3d> randomPoints(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1600.0, 1600.0);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& x : p) x = {u(rng), u(rng), u(rng)};
  return p;
}

std::string header(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string h, line;
  while (std::getline(in, line) && line != "end_header") h += line + "\n";
  return h + "end_header\n";
}

TEST(PlyFormat, BinaryAndAsciiPointCloudsReadBackAsTheSamePoints) {
  const fs::path dir = testing::freshTempDir("ply_format_points");
  const auto points = randomPoints(1000, 7), normals = randomPoints(1000, 8);
  writePointCloudPly(dir / "a.ply", points, normals, PlyFormat::Ascii);
  writePointCloudPly(dir / "b.ply", points, normals, PlyFormat::Binary);
  const auto a = readPointCloud(dir / "a.ply"), b = readPointCloud(dir / "b.ply");
  ASSERT_EQ(a.size(), points.size());
  ASSERT_EQ(b.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(b[i], points[i].cast<float>().cast<double>());  // float, as both headers declare
    EXPECT_LT((a[i] - points[i]).norm(), 1e-6);               // "%.6f"
  }
  // Same header but the format line, then exactly six floats per vertex.
  std::string ha = header(dir / "a.ply"), hb = header(dir / "b.ply");
  EXPECT_NE(hb.find("format binary_little_endian 1.0\n"), std::string::npos);
  hb.replace(hb.find("binary_little_endian"), 20, "ascii");
  EXPECT_EQ(ha, hb);
  EXPECT_EQ(fs::file_size(dir / "b.ply"), header(dir / "b.ply").size() + 24 * points.size());
}

TEST(PlyFormat, BinaryPathHoldsTargetsColoursAndEdges) {
  const fs::path dir = testing::freshTempDir("ply_format_path");
  ScanResult scan;
  const auto targets = randomPoints(5, 3);
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const bool surface = i % 2 == 0;
    scan.addProbe({targets[i], {}, surface ? ProbeOutcome::Surface : ProbeOutcome::Boundary, targets[i]}, -1);
    if (surface) {
      scan.points.push_back(targets[i]);
      scan.normals.push_back(Eigen::Vector3d::UnitZ());
    }
  }
  writePathPly(dir / "path.ply", scan, PlyFormat::Binary);
  const auto read = readPointCloud(dir / "path.ply");
  ASSERT_EQ(read.size(), targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i)
    EXPECT_EQ(read[i], targets[i].cast<float>().cast<double>());
  const std::size_t h = header(dir / "path.ply").size();
  ASSERT_EQ(fs::file_size(dir / "path.ply"), h + 15 * 5 + 8 * 4);
  std::ifstream in(dir / "path.ply", std::ios::binary);
  std::vector<char> bytes(fs::file_size(dir / "path.ply"));
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_EQ(static_cast<unsigned char>(bytes[h + 12 + 1]), 220u);     // first probe: surface, yellow
  EXPECT_EQ(static_cast<unsigned char>(bytes[h + 15 + 12 + 1]), 0u);  // second: boundary, red
  std::int32_t edge[2];
  std::memcpy(edge, bytes.data() + h + 15 * 5 + 8 * 3, 8);
  EXPECT_EQ(edge[0], 3);
  EXPECT_EQ(edge[1], 4);
}

TEST(PlyFormat, ParseNamesTheOption) {
  EXPECT_EQ(parsePlyFormat("binary"), PlyFormat::Binary);
  EXPECT_EQ(parsePlyFormat(toString(PlyFormat::Ascii)), PlyFormat::Ascii);
  try {
    parsePlyFormat("bin");
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.option(), "format");
  }
}

}  // namespace
}  // namespace csfa
