// `csfa scan --robot ur10e` as a user runs it: the robot files and metrics, a base out of reach that
// reports instead of failing, one-line errors for bad robot options.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

#ifdef CSFA_CLI_PATH
struct CliResult {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

CliResult csfa(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd =
      std::string(CSFA_CLI_PATH) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  return {WEXITSTATUS(status), slurp(out), slurp(err)};
}

std::size_t lineCount(const fs::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

class RobotCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("csfa_robot_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

const std::string kPlate = "scan --piece flat_plate --step 6 --kappa 0 --quiet ";

TEST_F(RobotCli, WritesJointsRoboDkAndRobotMetrics) {
  const fs::path out = dir_ / "scan";
  const CliResult r =
      csfa(kPlate + "--robot ur10e --base 0,-700,-300 --motion-limit 0.05 --out " + out.string(), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json m = nlohmann::json::parse(slurp(out / "metrics.json"));
  const nlohmann::json& robot = m.at("robot");
  EXPECT_EQ(robot.at("unreachable").get<int>(), 0);
  EXPECT_EQ(robot.at("reachable").get<std::size_t>(), m.at("probes").get<std::size_t>());
  EXPECT_EQ(robot.at("joint_travel_rad").size(), 6u);
  EXPECT_GT(robot.at("scan_time_s").get<double>(), robot.at("dwell_time_s").get<double>());
  // joints.csv: header + start + one row per probe + one safe-point row per transit.
  EXPECT_EQ(lineCount(out / "joints.csv"),
            2 + robot.at("reachable").get<std::size_t>() + robot.at("transits").get<std::size_t>());
  EXPECT_EQ(lineCount(out / "path_robodk.csv"), robot.at("reachable").get<std::size_t>());
  const nlohmann::json run = nlohmann::json::parse(slurp(out / "run.json"));
  EXPECT_EQ(run.at("options").at("robot").get<std::string>(), "ur10e");
  EXPECT_EQ(run.at("options").at("base"), nlohmann::json::parse("[0.0, -700.0, -300.0, 0.0, 0.0, 0.0]"));
  EXPECT_EQ(run.at("options").at("motion_limit").get<double>(), 0.05);
}

TEST_F(RobotCli, BaseOutOfReachReportsUnreachableArea) {
  const fs::path out = dir_ / "far";
  const CliResult r = csfa(kPlate + "--robot ur10e --base 0,-3000,-300 --out " + out.string(), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json m = nlohmann::json::parse(slurp(out / "metrics.json"));
  EXPECT_FALSE(m.at("robot").at("start_reachable").get<bool>());
  EXPECT_NEAR(m.at("robot").at("unreachable_area_mm2").get<double>(), m.at("area_mm2").get<double>(), 1e-6);
}

TEST_F(RobotCli, AvoidingScanIsCheckedAgainstTheMeshAndRepeatsByteForByte) {
  // The paper's motion-limit policy with every transit planned against the discovered points; the true
  // check against the mesh finds no contact, and the same seed writes the same joint path.
  const std::string args = kPlate +
                           "--robot ur10e --base 0,-700,-300 --motion-limit 0.05 --avoid-collisions "
                           "--check-collisions --plan-seed 3 --out ";
  const fs::path a = dir_ / "a", b = dir_ / "b";
  const CliResult first = csfa(args + a.string(), dir_);
  ASSERT_EQ(first.code, 0) << first.err;
  ASSERT_EQ(csfa(args + b.string(), dir_).code, 0);
  EXPECT_EQ(slurp(a / "joints.csv"), slurp(b / "joints.csv"));
  const nlohmann::json m = nlohmann::json::parse(slurp(a / "metrics.json"));
  const nlohmann::json& robot = m.at("robot");
  EXPECT_EQ(robot.at("collisions").get<std::size_t>(), 0u);
  EXPECT_GT(robot.at("min_clearance_mm").get<double>(), 0.0);
  // No reading was taken in contact, so none is left out of the clear coverage.
  EXPECT_EQ(robot.at("measuring_contacts").get<std::size_t>(), 0u);
  EXPECT_TRUE(robot.at("contact_probes").empty());
  EXPECT_EQ(robot.at("coverage_clear").get<double>(), m.at("coverage").get<double>());
  EXPECT_EQ(first.err, "");  // --quiet
  const std::string loud = args.substr(0, args.find("--quiet")) + args.substr(args.find("--quiet") + 8);
  const CliResult told = csfa(loud + (dir_ / "c").string(), dir_);
  ASSERT_EQ(told.code, 0) << told.err;
  EXPECT_NE(told.err.find("scan: robot: 0 of "), std::string::npos) << told.err;
  const nlohmann::json& avoid = robot.at("avoidance");
  EXPECT_GT(robot.at("transits").get<std::size_t>(), 0u);
  // Every transit was either planned direct or kept the safe point.
  EXPECT_EQ(avoid.at("planned_transits").get<std::size_t>() + avoid.at("via_safe_point").get<std::size_t>(),
            robot.at("transits").get<std::size_t>());
  // The flat plate: nothing blocked, so nothing skipped and every target measured at the stand-off.
  EXPECT_EQ(avoid.at("skipped_targets").get<std::size_t>(), 0u);
  EXPECT_EQ(avoid.at("shifted_standoffs").get<std::size_t>(), 0u);
  EXPECT_GT(avoid.at("guessed_points").get<std::size_t>(), 0u);
  EXPECT_EQ(avoid.at("camera_views").get<std::size_t>(), 9u);  // the cell views before the scan
  EXPECT_GT(avoid.at("camera_points").get<std::size_t>(), 0u);
  EXPECT_EQ(avoid.at("seen_targets").get<std::size_t>(), 0u);       // nothing skipped
  EXPECT_EQ(avoid.at("revisited_targets").get<std::size_t>(), 0u);  // nor missed
  EXPECT_FALSE(avoid.at("start_refused").get<bool>());
  EXPECT_EQ(lineCount(a / "joints.csv"), 2 + robot.at("reachable").get<std::size_t>() +
                                             avoid.at("via_safe_point").get<std::size_t>() +
                                             avoid.at("waypoints").get<std::size_t>());
}

TEST_F(RobotCli, BadRobotOptionsAreOneLineErrors) {
  for (const std::string args : {"--robot ur5 --base 0,0,0",
                                 "--robot ur10e",
                                 "--robot ur10e --base 1,2",
                                 "--robot ur10e --base 0,-700,-300 --motion-limit -1",
                                 "--base 0,0,0",
                                 "--check-collisions",
                                 "--floor -50",
                                 "--robot ur10e --base 0,-700,-300 --head-radius 0",
                                 "--robot ur10e --base 0,-700,-300 --floor nan",
                                 "--avoid-collisions",
                                 "--robot ur10e --base 0,-700,-300 --avoid-collisions --avoid-margin -1",
                                 "--robot ur10e --base 0,-700,-300 --avoid-collisions --plan-iterations 0",
                                 "--convex-rule",
                                 "--robot ur10e --base 0,-700,-300 --joint-centring -1",
                                 "--stream-above -3",
                                 "--robot ur10e --base 0,-700,-300 --measure-blocked",
                                 "--measure-blocked",
                                 "--robot ur10e --base 0,-700,-300 --avoid-collisions --avoid-frontier 11",
                                 "--robot ur10e --base 0,-700,-300 --standoff-shift 12",
                                 "--robot ur10e --base 0,-700,-300 --standoff-shift nan",
                                 "--robot ur10e --base 0,-700,-300 --avoid-views 3",
                                 "--robot ur10e --base 0,-700,-300 --view-fov 60",
                                 "--robot ur10e --base 0,-700,-300 --avoid-collisions --avoid-views 65",
                                 "--robot ur10e --base 0,-700,-300 --avoid-collisions --view-rays 1",
                                 "--robot ur10e --base 0,-700,-300 --avoid-collisions --view-fov 0",
                                 "--robot ur10e --base 0,-700,-300 --avoid-collisions --view-noise nan",
                                 "--robot ur10e --base 0,-700,-300 --avoid-collisions --view-range -5",
                                 "--robot ur10e --base 0,-700,-300 --avoid-collisions --view-cell 0",
                                 "--robot ur10e --base 0,-700,-300 --refused-seen 65",
                                 "--robot ur10e --base 0,-700,-300 --tilt-rings 4",
                                 "--robot ur10e --base 0,-700,-300 --tilt-directions 0",
                                 "--robot ur10e --base 0,-700,-300 --revisit-tilt 46",
                                 "--robot ur10e --base 0,-700,-300 --revisit-tilt nan"}) {
    const CliResult r = csfa(kPlate + args + " --out " + (dir_ / "bad").string(), dir_);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "bad")) << args;
  }
}
#endif

}  // namespace
