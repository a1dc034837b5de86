// The output folder under concurrent runs and signals, as a user meets it: the real binary, started in
// the background and interrupted (issue 12, findings 1 and 8).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "csfa/io/scan_files.h"
#include "support/fixtures.h"

extern char** environ;

namespace csfa {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `csfa args...` in the background, stdout and stderr to files in `dir` named after `tag`.
pid_t start(const std::vector<std::string>& args, const fs::path& dir, const std::string& tag) {
  std::vector<std::string> argv = {CSFA_CLI_PATH};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> raw;
  for (auto& a : argv) raw.push_back(a.data());
  raw.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 1, (dir / (tag + ".out")).c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&files, 2, (dir / (tag + ".err")).c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, raw[0], &files, nullptr, raw.data(), environ), 0);
  posix_spawn_file_actions_destroy(&files);
  return pid;
}

// Exit code, or 128 + signal when the process was killed by one.
int finish(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

bool waitFor(const std::function<bool()>& condition, std::chrono::seconds timeout) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// Everything in `dir` but the logs: name -> bytes (hidden files included).
std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files[e.path().filename().string()] = slurp(e.path());
  return files;
}

std::vector<std::string> entriesBeside(const fs::path& out) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::size_t plyVertexCount(const fs::path& ply) {
  std::ifstream in(ply);
  std::string word;
  while (in >> word)
    if (word == "vertex") {
      std::size_t n = 0;
      in >> n;
      return n;
    }
  return 0;
}

// About 10^6 probes: several seconds, so that a signal or a second run arrives while it scans.
std::vector<std::string> longScan(const fs::path& out, const std::string& step = "1") {
  return {"scan",   "--piece", "torus",   "--kappa", "0.0166667",
          "--step", step,      "--quiet", "--out",   out.string()};
}

TEST(OutputFolder, Issue12_SecondRunIntoTheSameOutRefusesAndTheFirstPublishesOneConsistentFolder) {
  const fs::path dir = testing::freshTempDir("issue12_concurrent");
  const fs::path out = dir / "scans" / "torus";
  const pid_t first = start(longScan(out, "1.5"), dir, "first");
  ASSERT_TRUE(
      waitFor([&] { return fs::exists(out.parent_path() / ".torus.lock"); }, std::chrono::seconds(60)));
  const pid_t second = start(longScan(out, "3"), dir, "second");
  const int secondCode = finish(second);
  const std::string secondErr = slurp(dir / "second.err");
  EXPECT_EQ(secondCode, 2) << secondErr;
  EXPECT_NE(secondErr.find("being written by another csfa run"), std::string::npos) << secondErr;
  EXPECT_EQ(std::count(secondErr.begin(), secondErr.end(), '\n'), 1) << secondErr;
  ASSERT_EQ(finish(first), 0) << slurp(dir / "first.err");
  // One run's files: the point count in metrics.json is the vertex count of points.ply.
  const auto metrics = nlohmann::json::parse(slurp(out / "metrics.json"));
  EXPECT_EQ(metrics["points"].get<std::size_t>(), plyVertexCount(out / "points.ply"));
  EXPECT_EQ(metrics["step_mm"].get<double>(), 1.5);
  EXPECT_EQ(entriesBeside(out), std::vector<std::string>{"torus"});  // no staging, no lock left
}

TEST(OutputFolder, Issue12_SigintStopsWithinASecondAndLeavesThePreviousFolderAndNoStaging) {
  const fs::path dir = testing::freshTempDir("issue12_sigint");
  const fs::path out = dir / "scans" / "torus";
  ASSERT_EQ(finish(start(longScan(out, "6"), dir, "earlier")), 0) << slurp(dir / "earlier.err");
  const auto before = contents(out);
  for (const int signal : {SIGINT, SIGTERM}) {
    const pid_t run = start(longScan(out), dir, "interrupted");
    ASSERT_TRUE(
        waitFor([&] { return entriesBeside(out).size() == 3; }, std::chrono::seconds(60)));  // lock, staging
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // well into the scan
    const auto sent = Clock::now();
    kill(run, signal);
    const int code = finish(run);
    const double seconds = std::chrono::duration<double>(Clock::now() - sent).count();
    const std::string err = slurp(dir / "interrupted.err");
    EXPECT_EQ(code, 128 + signal) << err;
    EXPECT_LT(seconds, 1.0) << "stopping took " << seconds << " s";
    EXPECT_NE(err.find(signal == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"),
              std::string::npos)
        << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_EQ(contents(out), before);                                  // the earlier run's files, untouched
    EXPECT_EQ(entriesBeside(out), std::vector<std::string>{"torus"});  // no staging data, no lock
  }
}

}  // namespace
}  // namespace csfa
