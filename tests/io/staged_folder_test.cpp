#include "csfa/io/staged_folder.h"

#include <gtest/gtest.h>

#include <fstream>

#include "csfa/error.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

namespace fs = std::filesystem;

void put(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string get(const fs::path& p) {
  std::ifstream in(p);
  std::string text;
  std::getline(in, text);
  return text;
}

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
  EXPECT_TRUE(fs::exists(out / "notes.txt"));    // not ours: left alone
  EXPECT_FALSE(fs::exists(out / "joints.csv"));  // ours from the earlier run: replaced by the new set
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "scan");  // no staging left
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

TEST(StagedFolder, ASecondWriterIsRefusedWhileTheFirstHoldsTheFolder) {
  // Regression: both runs staged in the same .NAME.partial and the folder published mixed their files.
  const fs::path dir = testing::freshTempDir("staged_lock");
  const fs::path out = dir / "scan";
  {
    StagedFolder first(out);
    put(first.file("points.ply"), "first");
    try {
      StagedFolder second(out);
      put(second.file("points.ply"), "second");
      second.commit();
      FAIL() << "a second writer was let in";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("being written by another csfa run (pid "), std::string::npos)
          << e.what();
    }
    put(first.file("run.json"), "{}");
    first.commit();
  }
  EXPECT_EQ(get(out / "points.ply"), "first");
  {
    StagedFolder third(out);  // the lock went with the first writer
    put(third.file("points.ply"), "third");
    third.commit();
  }
  EXPECT_EQ(get(out / "points.ply"), "third");
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "scan");  // no lock, no staging
}

TEST(StagedFolder, AUsersFolderNamedLikeTheOldStagingIsNeverDeleted) {
  // Regression: csfa removed ".scan.partial" with everything in it, whoever had made it.
  const fs::path dir = testing::freshTempDir("staged_users");
  const fs::path out = dir / "scan";
  for (const std::string name : {".scan.partial", ".scan.1-0.partial"}) {
    fs::create_directories(dir / name);
    put(dir / name / "mine.txt", "keep me");
  }
  {
    StagedFolder never(out);
    put(never.file("points.ply"), "x");
  }
  {
    StagedFolder f(out);
    put(f.file("run.json"), "{}");
    f.commit();
  }
  EXPECT_EQ(get(dir / ".scan.partial" / "mine.txt"), "keep me");
  EXPECT_EQ(get(dir / ".scan.1-0.partial" / "mine.txt"), "keep me");
  EXPECT_TRUE(fs::exists(out / "run.json"));
}

TEST(StagedFolder, StagingLeftByAKilledRunIsRemovedByTheNextRun) {
  const fs::path dir = testing::freshTempDir("staged_stale");
  const fs::path out = dir / "scan";
  const fs::path stale = dir / ".scan.999999-0.partial";
  fs::create_directories(stale);
  put(stale / ".csfa-staging", "staging folder of csfa");
  put(stale / "points.ply", "half-written");
  {
    StagedFolder f(out);
    put(f.file("run.json"), "{}");
    f.commit();
  }
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(get(out / ".csfa-files"), "run.json");
}

TEST(StagedFolder, AnotherFoldersStagingIsNotTakenForStale) {
  // ".scan.x.<pid>-0.partial" is the staging folder of a run into "scan.x", live or not.
  const fs::path dir = testing::freshTempDir("staged_neighbour");
  StagedFolder neighbour(dir / "scan.x");
  put(neighbour.file("points.ply"), "still being written");
  {
    StagedFolder f(dir / "scan");
    put(f.file("run.json"), "{}");
    f.commit();
  }
  EXPECT_EQ(get(neighbour.file("points.ply")), "still being written");
}

}  // namespace
}  // namespace csfa
