#include "csfa/io/scan_files.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "csfa/error.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

namespace fs = std::filesystem;

void put(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(ReadPointCloud, RejectsLyingHeadersAndNonNumbers) {
  const fs::path dir = testing::freshTempDir("read_cloud");
  put(dir / "huge.ply",
      "ply\nformat ascii 1.0\nelement vertex 999999999999\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n0 0 0\n");
  EXPECT_THROW(readPointCloud(dir / "huge.ply"), InputError);
  put(dir / "word.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n0 zero 0\n");
  EXPECT_THROW(readPointCloud(dir / "word.ply"), InputError);
  put(dir / "nan.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n0 nan 0\n");
  try {
    readPointCloud(dir / "nan.ply");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
  const std::vector<Eigen::Vector3d> pts = {{1, 2, 3}, {-4.5, 0.25, 1e3}};
  writePointCloudPly(dir / "ok.ply", pts, pts);
  EXPECT_EQ(readPointCloud(dir / "ok.ply"), pts);
}

TEST(ReadPointCloud, DataLinesMustMatchTheHeader) {
  // Regression: eight values per line under a six-property header were read as shifted vertices, and a
  // header claiming 10 vertices over 950 data lines evaluated 10 points; both exited 0.
  const fs::path dir = testing::freshTempDir("read_cloud_rows");
  const std::string header6 =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nend_header\n";
  put(dir / "eight.ply", header6 + "0 0 0 0 0 1 7 7\n1 0 0 0 0 1 7 7\n");
  std::string many =
      "ply\nformat ascii 1.0\nelement vertex 10\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  for (int i = 0; i < 950; ++i) many += std::to_string(i) + " 0 0\n";
  put(dir / "many.ply", many);
  put(dir / "five.ply", header6 + "0.5 0.5 0.5 0.5 0.5\n1.5 0.5 0.5 0.5 0.5 1.0\n");
  for (const auto& [file, expect] :
       {std::pair{"eight.ply", "more than the 6 values"}, std::pair{"many.ply", "950 data lines"},
        std::pair{"five.ply", "has 5 values"}}) {
    try {
      readPointCloud(dir / file);
      ADD_FAILURE() << file << " was read";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind((dir / file).string() + ": ", 0), 0u) << message;
      EXPECT_NE(message.find(expect), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
  // A mesh's vertex list with its faces after it still reads.
  put(dir / "mesh.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(readPointCloud(dir / "mesh.ply").size(), 3u);
}

TEST(ReadPointCloud, BinaryVertexCountMustMatchTheData) {
  const fs::path dir = testing::freshTempDir("read_cloud_binary");
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 200000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  put(dir / "huge.ply", header + std::string(1200, '\0'));
  try {
    readPointCloud(dir / "huge.ply");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("claims 200000000 vertex"), std::string::npos) << e.what();
  }
  // One vertex too many bytes: the count is wrong.
  put(dir / "extra.ply",
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n" +
          std::string(24, '\0'));
  EXPECT_THROW(readPointCloud(dir / "extra.ply"), InputError);
}

// The text writers over more rows than one output buffer (1 MiB) holds: every byte is that of
// printf("%.6f") lines written one after another.
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(WriteScanFiles, TextFilesArePrintfLinesInOrder) {
  const fs::path dir = testing::freshTempDir("parallel_text");
  ScanResult scan;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2000.0, 2000.0);
  const std::size_t n = 160'001;  // about 20 MB of path.csv
  for (std::size_t i = 0; i < n; ++i) {
    ProbeRecord r;
    r.target = {u(rng), u(rng), 1e-7 * u(rng)};
    r.pose = {r.target + Eigen::Vector3d(0, 0, 30), Eigen::Vector3d(0, 0, -1)};
    if (i % 7 != 3) {
      r.outcome = ProbeOutcome::Surface;
      r.measured = r.target + Eigen::Vector3d(0.001 * u(rng), 0, -0.5);
    }
    scan.addProbe(r, -1);
    if (r.outcome == ProbeOutcome::Surface) {
      scan.points.push_back(r.measured);
      scan.normals.push_back(Eigen::Vector3d(u(rng), u(rng), 3000.0).normalized());
    }
  }
  writePathCsv(dir / "path.csv", scan);
  writePathPly(dir / "path.ply", scan);
  writePointCloudPly(dir / "points.ply", scan.points, scan.normals);

  auto f = [](double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.6f", v);
    return std::string(b);
  };
  auto v3 = [&](const Eigen::Vector3d& v, const char* sep) {
    return f(v.x()) + sep + f(v.y()) + sep + f(v.z());
  };
  std::string csv = "index,target_x,target_y,target_z,result,measured_x,measured_y,measured_z\n";
  std::string path, edges;
  std::size_t i = 0;
  for (const ProbeRecord& r : scan.probeRecords()) {
    const bool surface = r.outcome == ProbeOutcome::Surface;
    csv += std::to_string(i) + "," + v3(r.target, ",") + "," +
           (surface ? "surface," + v3(r.measured, ",") + "\n" : std::string("boundary,,,\n"));
    path += v3(r.target, " ") + (surface ? " 255 220 0\n" : " 255 0 0\n");
    if (i > 0) edges += std::to_string(i - 1) + " " + std::to_string(i) + "\n";
    ++i;
  }
  ASSERT_EQ(i, n);
  EXPECT_TRUE(slurp(dir / "path.csv") == csv);
  const std::string ply = slurp(dir / "path.ply");
  const std::size_t body = ply.find("end_header\n") + 11;
  EXPECT_TRUE(ply.substr(body) == path + edges);
  std::string points;
  for (std::size_t k = 0; k < scan.points.size(); ++k)
    points += v3(scan.points[k], " ") + " " + v3(scan.normals[k], " ") + "\n";
  const std::string cloud = slurp(dir / "points.ply");
  EXPECT_TRUE(cloud.substr(cloud.find("end_header\n") + 11) == points);
  EXPECT_GT(scan.points.size(), 100'000u);
}

}  // namespace
}  // namespace csfa
