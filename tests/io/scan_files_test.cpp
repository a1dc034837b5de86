#include "csfa/io/scan_files.h"

#include <gtest/gtest.h>

#include <fstream>

#include "csfa/error.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

namespace fs = std::filesystem;

void put(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(StagedFolder, TrailingSlashAndRerunKeepTheFolderAndTheUsersFiles) {
  // Regression: "--out DIR/" put the staging folder inside DIR, and commit() then deleted both.
  const fs::path dir = testing::freshTempDir("staged_slash");
  const fs::path out = dir / "scan";
  {
    StagedFolder f(out.string() + "/");
    put(f.file("run.json"), "{}");
    put(f.file("points.ply"), "first");
    put(f.file("joints.csv"), "robot run only");
    f.commit();
  }
  ASSERT_TRUE(fs::exists(out / "points.ply"));
  put(out / "notes.txt", "mine");
  {
    StagedFolder f(out.string() + "/");
    put(f.file("run.json"), "{}");
    put(f.file("points.ply"), "second");
    f.commit();
  }
  std::ifstream in(out / "points.ply");
  std::string text;
  in >> text;
  EXPECT_EQ(text, "second");
  EXPECT_TRUE(fs::exists(out / "notes.txt"));     // not ours: left alone
  EXPECT_FALSE(fs::exists(out / "joints.csv"));   // ours from the earlier run: replaced by the new set
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename(), "scan");  // no staging left
}

TEST(StagedFolder, UncommittedLeavesNothingAndForeignFoldersAreRefused) {
  const fs::path dir = testing::freshTempDir("staged_abort");
  {
    StagedFolder f(dir / "never");
    put(f.file("points.ply"), "x");
  }
  EXPECT_FALSE(fs::exists(dir / "never"));
  EXPECT_TRUE(fs::is_empty(dir));
  fs::create_directories(dir / "photos");
  put(dir / "photos" / "cat.jpg", "meow");
  EXPECT_THROW(StagedFolder(dir / "photos"), InputError);
  put(dir / "file", "x");
  EXPECT_THROW(StagedFolder(dir / "file"), InputError);
}

TEST(ReadPointCloud, RejectsLyingHeadersAndNonNumbers) {
  const fs::path dir = testing::freshTempDir("read_cloud");
  put(dir / "huge.ply", "ply\nformat ascii 1.0\nelement vertex 999999999999\nproperty float x\nproperty float y\n"
                        "property float z\nend_header\n0 0 0\n");
  EXPECT_THROW(readPointCloud(dir / "huge.ply"), InputError);
  put(dir / "word.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                        "property float z\nend_header\n0 zero 0\n");
  EXPECT_THROW(readPointCloud(dir / "word.ply"), InputError);
  put(dir / "nan.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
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

}  // namespace
}  // namespace csfa
