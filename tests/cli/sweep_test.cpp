// csfa sweep as a user runs it: the in-process sweep, the same cases as emitted command lines run by
// GNU parallel, re-runs, collect's report, refused specs; csfa scan --format binary.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "csfa/io/scan_files.h"
#include "csfa/mesh/load.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  int code = -1;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Outcome shell(const std::string& cmd, const fs::path& dir) {
  const int status = std::system(("cd " + dir.string() + " && " + cmd + " >stdout.txt 2>stderr.txt").c_str());
  return {WEXITSTATUS(status), slurp(dir / "stderr.txt")};
}

Outcome csfa(const std::string& args, const fs::path& dir) {
  return shell(std::string(CSFA_CLI_PATH) + " " + args, dir);
}

void put(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// Each (spec, message) as spec.json in `dir`, run with `args`: exit 2, one line holding the message, and
// none of `unwritten` (paths in `dir`) left behind.
void expectEachRefused(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& cases,
                       const std::string& args, const std::vector<std::string>& unwritten) {
  for (const auto& [spec, message] : cases) {
    put(dir / "spec.json", spec);
    const Outcome r = csfa(args, dir);
    EXPECT_EQ(r.code, 2) << spec;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << spec << " -> " << r.err;
    for (const std::string& path : unwritten) EXPECT_FALSE(fs::exists(dir / path)) << spec << ": " << path;
  }
}

// Four cases of a few hundred probes each: seconds in all.
const char* kSpec = R"({"pieces": ["flat_plate", "saddle"], "step": [7, 8], "online": [true]})";

TEST(CliSweep, GnuParallelRunningTheEmittedJobsGivesTheInProcessTable) {
  const fs::path dir = testing::freshTempDir("sweep_parallel");
  put(dir / "spec.json", kSpec);
  ASSERT_EQ(csfa("sweep spec.json --out local --quiet", dir).code, 0);
  const std::string table = slurp(dir / "local/sweep.csv");
  ASSERT_EQ(std::count(table.begin(), table.end(), '\n'), 5);  // header + 4 cases
  EXPECT_NE(table.find("\n3,0003_saddle_step-8_online-true,piece:saddle,8,true,"), std::string::npos);
  EXPECT_EQ(table.find("seconds"), std::string::npos);

  ASSERT_EQ(csfa("sweep spec.json --emit-jobs jobs.txt --out jobs --quiet", dir).code, 0);
  const std::string jobs = slurp(dir / "jobs.txt");
  EXPECT_EQ(std::count(jobs.begin(), jobs.end(), '\n'), 4);
  EXPECT_NE(jobs.find(" scan --piece saddle --step 7 --online --out "), std::string::npos);
  if (std::system("command -v parallel >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "GNU parallel is not installed (Debian package parallel; scripts/setup.sh installs it)";
  ASSERT_EQ(shell("parallel -j 2 --halt now,fail=1 < jobs.txt", dir).code, 0);
  const Outcome collected = csfa("sweep collect jobs", dir);
  ASSERT_EQ(collected.code, 0) << collected.err;
  EXPECT_EQ(slurp(dir / "jobs/sweep.csv"), table);
  for (const char* c : {"0000_flat-plate_step-7_online-true", "0003_saddle_step-8_online-true"})
    for (const char* f : {"metrics.json", "points.ply", "path.csv", "path.ply"})
      EXPECT_EQ(slurp(dir / "jobs" / c / f), slurp(dir / "local" / c / f)) << c << "/" << f;
}

TEST(CliSweep, ReRunSkipsFinishedCasesAndRunsTheRest) {
  const fs::path dir = testing::freshTempDir("sweep_rerun");
  put(dir / "spec.json", R"({"pieces": ["flat_plate"], "online": [true], "step": [7, 8]})");
  ASSERT_EQ(csfa("sweep spec.json --out out", dir).code, 0);
  const fs::path kept = dir / "out/0000_flat-plate_online-true_step-7/metrics.json";
  const auto stamp = fs::last_write_time(kept);
  put(dir / "out/0001_flat-plate_online-true_step-8/run.json", "{");  // unfinished: run it again
  put(dir / "spec.json", R"({"pieces": ["flat_plate"], "online": [true], "step": [7, 8, 6]})");
  const Outcome again = csfa("sweep spec.json --out out", dir);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("3 cases, 1 finished, 2 to run"), std::string::npos) << again.err;
  EXPECT_EQ(fs::last_write_time(kept), stamp);
  EXPECT_NE(slurp(dir / "out/0001_flat-plate_online-true_step-8/run.json"), "{");
  const std::string table = slurp(dir / "out/sweep.csv");
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 4);
}

TEST(CliSweep, CollectReportsMissingAndDuplicatedCases) {
  const fs::path dir = testing::freshTempDir("sweep_collect");
  put(dir / "spec.json", R"({"pieces": ["flat_plate"], "online": [true], "step": [7, 8]})");
  ASSERT_EQ(csfa("sweep spec.json --out out --quiet", dir).code, 0);
  fs::remove_all(dir / "out/0000_flat-plate_online-true_step-7");
  fs::copy(dir / "out/0001_flat-plate_online-true_step-8", dir / "out/copy");
  const Outcome r = csfa("sweep collect out", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("missing 0000_flat-plate_online-true_step-7"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("duplicated 0001_flat-plate_online-true_step-8"), std::string::npos) << r.err;
  const auto report = nlohmann::json::parse(slurp(dir / "out/sweep.json"));
  EXPECT_EQ(report["found"], 1);
  EXPECT_EQ(report["missing"], nlohmann::json::array({"0000_flat-plate_online-true_step-7"}));
  EXPECT_EQ(csfa("sweep collect spec.json", dir).code, 2);  // not a sweep folder
}

TEST(CliSweep, BadSpecsAreOneLineExitTwoAndWriteNothing) {
  const fs::path dir = testing::freshTempDir("sweep_bad");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"pieces": ["flat_plate"], "stepp": [3]})", "unknown key 'stepp'"},
      {R"({"pieces": ["flat_plate"], "step": 3})", "step: the value must be a list"},
      {R"({"pieces": ["flat_plate"], "step": []})", "empty"},
      {R"({"pieces": ["flat_plate"], "step": [3,)", "malformed JSON"},
      {R"({"step": [3]})", "no parts"},
      {R"({"pieces": ["no_such_piece"]})", "no_such_piece"},
      {R"({"pieces": ["flat_plate"], "step": [-1]})", "step: must be in"},
      {R"({"pieces": ["flat_plate"], "online": [1]})", "online: a flag takes true or false"},
      {R"({"pieces": ["flat_plate"], "format": ["bin"]})", "format: 'bin'"},
      {R"(["flat_plate"])", "not a JSON object"},
      // A case whose options refuse one another (here: staggered rows need the shortest order).
      {R"({"pieces": ["flat_plate"], "online": [true], "stagger_rows": [true]})",
       "stagger_rows: applies to --order shortest"},
      {R"({"pieces": ["flat_plate"], "online": [true], "robot": ["ur10e"]})", "base: is required"},
      {R"({"pieces": ["flat_plate"], "online": [true], "order": ["shortest"], "arm_rows": [true]})",
       "arm_rows: needs --robot"},
      // A step too large for the curvature given (Eq. (3)): refused before the first case, not at it.
      {R"({"pieces": ["bowl"], "kappa": [0.0167], "step": [3, 150]})", "kappa: step 150 mm is too large"},
  };
  expectEachRefused(dir, cases, "sweep spec.json --out out --emit-jobs jobs.txt", {"out", "jobs.txt"});
}

// Run here, a sweep reads its meshes before it writes anything: one it cannot read, or one whose part is
// smaller than a step (a file in metres), ends it with one line and nothing written. Regression: the
// folder and sweep_spec.json were left behind.
TEST(CliSweep, MeshesAreReadBeforeAnythingIsWritten) {
  const fs::path dir = testing::freshTempDir("sweep_bad_mesh");
  put(dir / "garbage.stl", "this is not an stl file at all");
  writeStl(testing::gridPlane(0.05, 10), dir / "metres.stl");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"meshes": ["garbage.stl"], "online": [true]})", "garbage.stl: cannot parse"},
      {R"({"meshes": ["metres.stl"], "online": [true], "step": [3]})", "less than one step (3 mm)"},
  };
  expectEachRefused(dir, cases, "sweep spec.json --out out --quiet", {"out"});
}

TEST(CliScan, BinaryPlyHoldsTheAsciiPointsAndTheSameMetrics) {
  const fs::path dir = testing::freshTempDir("scan_binary");
  ASSERT_EQ(csfa("scan --piece saddle --step 8 --online --out a --quiet", dir).code, 0);
  ASSERT_EQ(csfa("scan --piece saddle --step 8 --online --format binary --out b --quiet", dir).code, 0);
  EXPECT_EQ(slurp(dir / "a/metrics.json"), slurp(dir / "b/metrics.json"));
  EXPECT_EQ(slurp(dir / "a/path.csv"), slurp(dir / "b/path.csv"));
  EXPECT_NE(slurp(dir / "b/points.ply").find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir / "b/run.json"))["options"]["format"], "binary");
  for (const char* f : {"points.ply", "path.ply"}) {
    const auto a = readPointCloud(dir / "a" / f), b = readPointCloud(dir / "b" / f);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 100u);
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_LT((a[i] - b[i]).norm(), 1e-3) << f << " " << i;
    EXPECT_LT(fs::file_size(dir / "b" / f), fs::file_size(dir / "a" / f) / 2) << f;
  }
  const Outcome bad = csfa("scan --piece saddle --format bin --out c", dir);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--format"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace csfa
