#include "csfa/io/scan_files.h"

#include <gtest/gtest.h>

#include <fstream>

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

TEST(ReadPointCloud, Issue12_DataLinesMustMatchTheHeader) {
  // Regression: eight values per line under a six-property header were read as shifted vertices, and a
  // header claiming 10 vertices over 950 data lines evaluated 10 points; both exited 0.
  const fs::path dir = testing::freshTempDir("issue12_read_cloud");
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

TEST(ReadPointCloud, Issue12_BinaryVertexCountMustMatchTheData) {
  const fs::path dir = testing::freshTempDir("issue12_read_cloud_binary");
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

}  // namespace
}  // namespace csfa
