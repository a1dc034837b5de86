// The output folder under concurrent runs and signals, as a user meets it: the real binary, started in
// the background and interrupted (a second run into the same folder, an interrupt); checkpoint and resume of
// an interrupted scan (--checkpoint-every, --resume); `csfa mesh --out` all-or-nothing.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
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

TEST(OutputFolder, SecondRunIntoTheSameOutRefusesAndTheFirstPublishesOneConsistentFolder) {
  const fs::path dir = testing::freshTempDir("concurrent");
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

// A run's --out may be an earlier csfa output folder, whose files it replaces; but not the folder its
// own input comes from (the raster of a scan written over the scan would leave the raster alone), nor
// another kind of output (a curvature run over a scan).
TEST(OutputFolder, ARunDoesNotWriteOverItsInputNorAnotherKindOfOutput) {
  const fs::path dir = testing::freshTempDir("reads_out");
  const fs::path scan = dir / "plate";
  const auto run = [&](const std::vector<std::string>& args, const std::string& tag) {
    return finish(start(args, dir, tag));
  };
  ASSERT_EQ(run({"scan", "--piece", "flat_plate", "--kappa", "0", "--step", "6", "--record", "--quiet",
                 "--out", scan.string()},
                "scan"),
            0)
      << slurp(dir / "scan.err");
  const auto before = contents(scan);
  ASSERT_TRUE(before.count("points.ply") && before.count("readings.csv"));
  struct Case {
    std::vector<std::string> args;
    std::string option;
  };
  const std::string same = (dir / "." / "plate" / "").string();  // the same folder, spelt otherwise
  const Case cases[] = {
      {{"raster", "--scan", scan.string(), "--out", scan.string()}, "another kind of csfa output"},
      {{"raster", "--scan", scan.string(), "--out", same}, "another kind of csfa output"},
      {{"replay", "--readings", (scan / "readings.csv").string(), "--kappa", "0", "--step", "6", "--out",
        scan.string()},
       "--readings reads readings.csv"},
      {{"curvature", "--piece", "flat_plate", "--quiet", "--out", scan.string()},
       "another kind of csfa output"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(run(c.args, "refused"), 2) << c.args[0];
    const std::string err = slurp(dir / "refused.err");
    EXPECT_NE(err.find(c.option), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_EQ(contents(scan), before) << c.args[0];
  }
  // Beside it, or in a folder inside it, is fine.
  const fs::path raster = dir / "raster";
  EXPECT_EQ(run({"raster", "--scan", scan.string(), "--out", raster.string()}, "beside"), 0)
      << slurp(dir / "beside.err");
  EXPECT_EQ(contents(scan), before);
  // A scan into the raster's folder is refused too; a scan again into the scan's folder replaces it.
  const auto rasterFiles = contents(raster);
  const std::vector<std::string> plate = {"scan", "--piece", "flat_plate", "--kappa",
                                          "0",    "--step",  "6",          "--quiet"};
  std::vector<std::string> intoRaster = plate, intoScan = plate;
  intoRaster.insert(intoRaster.end(), {"--out", raster.string()});
  intoScan.insert(intoScan.end(), {"--seed", "2", "--out", scan.string()});
  EXPECT_EQ(run(intoRaster, "refused"), 2);
  EXPECT_NE(slurp(dir / "refused.err").find("another kind of csfa output (raster.csv"), std::string::npos)
      << slurp(dir / "refused.err");
  EXPECT_EQ(contents(raster), rasterFiles);
  EXPECT_EQ(run(intoScan, "again"), 0) << slurp(dir / "again.err");
  EXPECT_NE(contents(scan), before);
  EXPECT_FALSE(fs::exists(scan / "readings.csv"));  // the earlier run's file, not written this time
}

TEST(OutputFolder, SigintStopsWithinASecondAndLeavesThePreviousFolderAndNoStaging) {
  const fs::path dir = testing::freshTempDir("sigint");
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

// ---- Checkpoint and resume ----

// A small scan (3847 probes, about 0.4 s) with noise, recorded, so that readings.csv is compared too.
std::vector<std::string> smallScan(const fs::path& out, std::vector<std::string> extra = {},
                                   const std::string& every = "500") {
  std::vector<std::string> args = {
      "scan", "--piece", "saddle", "--kappa",   "0.0066667", "--step", "6", "--record", "--checkpoint-every",
      every,  "--quiet", "--out",  out.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// Exit code of `csfa args...` with CSFA_TEST_STOP_AFTER_PROBES=stop (none when empty).
int runWithStop(const std::vector<std::string>& args, const fs::path& dir, const std::string& stop) {
  if (!stop.empty()) setenv("CSFA_TEST_STOP_AFTER_PROBES", stop.c_str(), 1);
  const pid_t pid = start(args, dir, "run");
  unsetenv("CSFA_TEST_STOP_AFTER_PROBES");
  return finish(pid);
}

// Every file of the folder byte for byte, run.json without its wall times, command line and resume note.
std::map<std::string, std::string> published(const fs::path& out) {
  auto files = contents(out);
  auto run = nlohmann::json::parse(files.at("run.json"));
  run.erase("timing_s");
  run.erase("command_line");
  run.erase("resumed");
  files["run.json"] = run.dump();
  return files;
}

std::size_t checkpointProbes(const fs::path& out) {
  const fs::path state = out.parent_path() / ("." + out.filename().string() + ".checkpoint") / "state.json";
  return nlohmann::json::parse(slurp(state))["probes"].get<std::size_t>();
}

// Kill at `stops` in turn (each resumed run stopped at the next), then resume to the end: every file as
// the uninterrupted run's, and nothing left beside the folder.
void killAndResume(const std::string& name, const std::vector<std::string>& extra,
                   const std::vector<std::pair<std::string, std::size_t>>& stops) {
  const fs::path dir = testing::freshTempDir("checkpoint_" + name);
  const fs::path ref = dir / "ref" / "scan", out = dir / "killed" / "scan";
  ASSERT_EQ(runWithStop(smallScan(ref, extra), dir, ""), 0) << slurp(dir / "run.err");
  std::vector<std::string> args = smallScan(out, extra);
  for (const auto& [stop, expectedCheckpoint] : stops) {
    const int code = runWithStop(args, dir, stop);
    const int signal = stop.find(":int") != std::string::npos    ? SIGINT
                       : stop.find(":term") != std::string::npos ? SIGTERM
                                                                 : SIGKILL;
    ASSERT_EQ(code, 128 + signal) << stop << ": " << slurp(dir / "run.err");
    EXPECT_FALSE(fs::exists(out)) << stop;  // nothing published
    EXPECT_EQ(checkpointProbes(out), expectedCheckpoint) << stop;
    if (signal != SIGKILL) {
      const std::string err = slurp(dir / "run.err");
      EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
      EXPECT_NE(err.find("continue with csfa scan --resume " + out.string()), std::string::npos) << err;
      // The staging folder and the lock went; the checkpoint stayed.
      EXPECT_EQ(entriesBeside(out), std::vector<std::string>{".scan.checkpoint"});
    }
    args = {"scan", "--resume", out.string(), "--quiet"};
  }
  ASSERT_EQ(runWithStop(args, dir, ""), 0) << slurp(dir / "run.err");
  EXPECT_EQ(published(out), published(ref));
  EXPECT_EQ(entriesBeside(out), std::vector<std::string>{"scan"});  // checkpoint removed on publishing
  const auto run = nlohmann::json::parse(slurp(out / "run.json"));
  EXPECT_EQ(run["resumed"]["replayed_probes"].get<std::size_t>(), stops.back().second);
}

// Kill points, every 500 probes: between checkpoints, exactly at one (killed before it is written),
// just after one, by SIGINT and SIGTERM (a last checkpoint takes every probe), and a resumed run
// killed again.
TEST(Checkpoint, KilledBetweenCheckpointsResumesToIdenticalFiles) {
  killAndResume("between", {}, {{"700", 500}});
}
TEST(Checkpoint, KilledAtACheckpointBeforeItIsWrittenResumesFromThePreviousOne) {
  killAndResume("at", {}, {{"1500", 1000}});
}
TEST(Checkpoint, KilledJustAfterACheckpointResumesFromIt) { killAndResume("after", {}, {{"1501", 1500}}); }
TEST(Checkpoint, SigintAndSigtermKeepEveryProbeAndResumeToIdenticalFiles) {
  killAndResume("signals", {}, {{"2222:int", 2222}, {"3001:term", 3001}});
}
TEST(Checkpoint, AResumedRunKilledAgainResumesToIdenticalFiles) {
  killAndResume("twice", {}, {{"700", 500}, {"2100", 2000}, {"2600:int", 2600}});
}
// Sensors with more state: the point sensor (three positions per probe) under robust measurement with
// dropouts and outliers (counters, three random streams), and the line sensor (its remembered lines).
TEST(Checkpoint, StatefulSensorsResumeToIdenticalFiles) {
  killAndResume(
      "point_robust",
      {"--sensor", "point", "--robust", "--dropout", "0.02", "--outliers", "0.01", "--noise", "0.05"},
      {{"1234", 1000}});
  killAndResume("line", {"--sensor", "line:10"}, {{"1234", 1000}});
}
TEST(Checkpoint, RobotInTheLoopResumesToIdenticalFiles) {
  killAndResume("robot", {"--robot", "ur10e", "--base", "0,-700,-300", "--motion-limit", "0.05"},
                {{"1234", 1000}});
}

// Real signals from outside, at whatever probe the run has reached: SIGKILL after its first checkpoint
// and SIGINT, each resumed to the uninterrupted run's files.
TEST(Checkpoint, RealSigkillAndSigintResumeToIdenticalFiles) {
  const fs::path dir = testing::freshTempDir("checkpoint_real");
  const auto scan = [](const fs::path& out) {
    return std::vector<std::string>{"scan",    "--piece",   "saddle",
                                    "--kappa", "0.0066667", "--step",
                                    "2",       "--quiet",   "--checkpoint-every",
                                    "2000",    "--out",     out.string()};
  };
  const fs::path ref = dir / "ref";
  ASSERT_EQ(finish(start(scan(ref), dir, "ref")), 0) << slurp(dir / "ref.err");
  for (const int signal : {SIGKILL, SIGINT}) {
    const fs::path out = dir / ("killed" + std::to_string(signal));
    const pid_t run = start(scan(out), dir, "run");
    const fs::path state = dir / ("." + out.filename().string() + ".checkpoint") / "state.json";
    ASSERT_TRUE(waitFor([&] { return fs::exists(state); }, std::chrono::seconds(60)));
    kill(run, signal);
    const int code = finish(run);
    if (code == 0) continue;  // finished before the signal arrived: nothing to resume
    ASSERT_EQ(code, 128 + signal) << slurp(dir / "run.err");
    ASSERT_FALSE(fs::exists(out));
    ASSERT_EQ(finish(start({"scan", "--resume", out.string(), "--quiet"}, dir, "resume")), 0)
        << slurp(dir / "resume.err");
    EXPECT_EQ(published(out), published(ref)) << "signal " << signal;
  }
}

// The errors of --resume and --checkpoint-every: one line, exit 2.
TEST(Checkpoint, BadResumesAndCheckpointCountsAreOneLineErrors) {
  const fs::path dir = testing::freshTempDir("checkpoint_errors");
  const fs::path out = dir / "scan", checkpoint = dir / ".scan.checkpoint";
  auto expectError = [&](const std::vector<std::string>& args, const std::string& message) {
    const int code = finish(start(args, dir, "err"));
    const std::string err = slurp(dir / "err.err");
    EXPECT_EQ(code, 2) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find(message), std::string::npos) << "expected '" << message << "' in " << err;
  };
  for (const std::string bad : {"0", "-1", "abc", "1.5"})
    expectError(smallScan(out, {}, bad), "--checkpoint-every");
  expectError({"scan", "--resume", out.string()}, "has no checkpoint");
  ASSERT_EQ(runWithStop(smallScan(out), dir, "700"), 128 + SIGKILL);
  const std::string state = slurp(checkpoint / "state.json"), log = slurp(checkpoint / "readings.log");
  expectError({"scan", "--resume", out.string(), "--step", "3"}, "--step");
  expectError({"scan", "--resume", out.string(), "--piece", "bowl"}, "--piece");
  expectError({"scan", "--resume", out.string(), "--out", (dir / "other").string()}, "different folders");
  auto put = [](const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; };
  put(checkpoint / "readings.log", log.substr(0, log.size() / 2));  // truncated
  expectError({"scan", "--resume", out.string()}, "corrupt or truncated");
  std::string flipped = log;
  flipped[flipped.size() / 2] ^= 1;
  put(checkpoint / "readings.log", flipped);
  expectError({"scan", "--resume", out.string()}, "corrupt or truncated");
  put(checkpoint / "readings.log", log);
  put(checkpoint / "state.json", state.substr(0, state.size() / 2));
  expectError({"scan", "--resume", out.string()}, "corrupt or truncated");
  auto edited = nlohmann::json::parse(state);
  auto run = nlohmann::json::parse(edited["run"].get<std::string>());
  run["versions"]["csfa"] = "0.0.0-other";
  edited["run"] = run.dump();
  put(checkpoint / "state.json", edited.dump());
  expectError({"scan", "--resume", out.string()}, "another csfa build");
  // Options given beside --resume that agree with the checkpoint are accepted.
  put(checkpoint / "state.json", state);
  ASSERT_EQ(finish(start({"scan", "--resume", out.string(), "--step", "6", "--piece", "saddle", "--quiet"},
                         dir, "ok")),
            0)
      << slurp(dir / "ok.err");
}

// A write that fails midway (the file-size limit) leaves the earlier file as it was and nothing
// beside it. Before, the earlier file was truncated and then removed.
TEST(MeshOut, AFailedWriteLeavesTheEarlierFileIntactAndNoPartialFile) {
  const fs::path dir = testing::freshTempDir("mesh_out_atomic");
  const fs::path file = dir / "piece.stl";
  ASSERT_EQ(finish(start({"mesh", "flat_plate", "--out", file.string()}, dir, "first")), 0);
  const std::string before = slurp(file);
  const pid_t pid = fork();
  if (pid == 0) {
    const rlimit limit{4096, 4096};
    setrlimit(RLIMIT_FSIZE, &limit);
    signal(SIGXFSZ, SIG_IGN);  // the write fails with EFBIG instead of killing the process
    const std::string err = (dir / "second.err").string();
    freopen(err.c_str(), "w", stderr);
    execl(CSFA_CLI_PATH, CSFA_CLI_PATH, "mesh", "bowl", "--out", file.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const int code = finish(pid);
  const std::string err = slurp(dir / "second.err");
  EXPECT_EQ(code, 2) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(slurp(file), before);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() != ".err" && e.path().extension() != ".out")
      names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"piece.stl"});
}

}  // namespace
}  // namespace csfa
