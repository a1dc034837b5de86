// The drive loop: the same scan whatever sits behind the seams (a recording sensor, a replayed log, a
// robot that is told every move), cancellation, the start placement, the planner's ask/tell contract.
#include "csfa/scan/drive.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>

#include "csfa/error.h"
#include "csfa/io/readings_csv.h"
#include "csfa/io/scan_files.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/raycast/embree_scene.h"
#include "csfa/scan/record_replay.h"
#include "csfa/scan/simulated_scan.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

using testing::planeOptions;
using testing::PlaneSensor;

const Hypothesis kOrigin{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), -1};

void expectSameScan(const ScanResult& a, const ScanResult& b) {
  ASSERT_EQ(a.probeCount(), b.probeCount());
  for (std::size_t i = 0; i < a.probeCount(); ++i) {
    EXPECT_EQ(a.probe(i).target, b.probe(i).target) << i;
    EXPECT_EQ(a.probe(i).outcome, b.probe(i).outcome) << i;
  }
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.normals, b.normals);
}

TEST(Drive, RecordedReadingsReplayToTheSameScan) {
  PlaneSensor plane(30.0);
  RecordingSensor recorder(plane);
  CsfaPlanner first(planeOptions(3.0, 30.0));
  const ScanResult original = drive(first, recorder, kOrigin).scan;
  // One reading per probe plus the start placement's.
  ASSERT_EQ(recorder.log().size(), original.probeCount() + 1);
  ReplaySensor replay(recorder.log());
  CsfaPlanner second(planeOptions(3.0, 30.0));
  expectSameScan(drive(second, replay, kOrigin).scan, original);
  EXPECT_EQ(replay.used(), replay.size());
}

TEST(Drive, ReplayWithOtherOptionsNamesTheProbeThatDiverges) {
  PlaneSensor plane(30.0);
  RecordingSensor recorder(plane);
  CsfaPlanner first(planeOptions(3.0, 30.0));
  drive(first, recorder, kOrigin);
  ReplaySensor replay(recorder.log());
  CsfaPlanner other(planeOptions(4.0, 30.0));  // another step: probe 1 is elsewhere
  try {
    drive(other, replay, kOrigin);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("probe 2:"), std::string::npos) << e.what();
  }
  // A log that ends early names the first probe it cannot answer.
  std::vector<ReadingRecord> cut(recorder.log().begin(), recorder.log().begin() + 10);
  ReplaySensor shortLog(cut);
  CsfaPlanner again(planeOptions(3.0, 30.0));
  try {
    drive(again, shortLog, kOrigin);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("probe 10: the log ends after 10 readings"), std::string::npos)
        << e.what();
  }
}

TEST(Drive, CancellationStopsBeforeTheNextProbe) {
  PlaneSensor plane(30.0);
  std::atomic<bool> cancel{false};
  std::size_t calls = 0;
  DriveOptions o;
  o.cancel = &cancel;
  o.progressEvery = 50;
  o.progress = [&](const ScanProgress& p) {
    ++calls;
    EXPECT_EQ(p.probes, 50u);
    cancel = true;
  };
  CsfaPlanner planner(planeOptions(3.0, 30.0));
  const DriveResult r = drive(planner, plane, kOrigin, o);
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(calls, 1u);
  EXPECT_EQ(r.scan.probeCount(), 50u);
  CsfaPlanner full(planeOptions(3.0, 30.0));
  EXPECT_FALSE(drive(full, plane, kOrigin).cancelled);
}

TEST(Drive, StartThatSeesNoSurfaceNamesTheStart) {
  PlaneSensor plane(30.0);
  CsfaPlanner planner(planeOptions(3.0, 30.0));
  try {
    drive(planner, plane, {Eigen::Vector3d(0, 0, 20), Eigen::Vector3d::UnitZ(), -1});
    FAIL() << "no error";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.option(), "start");
  }
}

// A robot that remembers what it was told.
class LoggingRobot : public SimulatedUr10e {
 public:
  using SimulatedUr10e::SimulatedUr10e;
  void execute(const RobotMove& move) override {
    SimulatedUr10e::execute(move);
    told.push_back(move);
  }
  std::vector<RobotMove> told;
};

TEST(Drive, TheRobotIsToldEveryMoveBeforeTheSensorMeasures) {
  // A plate in front of a UR10e with a tight motion limit: steps, push-backs and safe-point transits.
  const TriangleMesh mesh = meshes::flatPlate(120, 120, 5);
  SimulatedScanOptions o;
  o.step = 6.0;
  o.kappa = 0.0;
  o.evaluate = false;
  o.robot.model = "ur10e";
  o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(-650.0, 0.0, -300.0));
  o.robot.motionLimit = 0.02;
  o.robot.motion.candidates = 4;
  const SimulatedScan reference = simulateScan(mesh, o);
  ASSERT_TRUE(reference.robot);
  ASSERT_GT(reference.robot->transits, 0u);

  LoggingRobot arm(ur10eOptions(o.robot), o.robot.motion.home);
  const ResolvedPlanner resolved = resolvePlanner(o, &mesh);
  const EmbreeScene scene(mesh);
  const std::unique_ptr<Sensor> laser = makeSensor(scene, o.sensor);
  const SimulatedScan s = scanWith(*laser, resolveStart(mesh, o), o, resolved, &arm);
  ASSERT_EQ(arm.told.size(), s.robot->moves.size());
  std::size_t safePoints = 0;
  for (std::size_t i = 0; i < arm.told.size(); ++i) {
    EXPECT_EQ(arm.told[i].q, s.robot->moves[i].q) << i;
    EXPECT_EQ(arm.told[i].kind, s.robot->moves[i].kind) << i;
    safePoints += arm.told[i].kind == MoveKind::SafePoint;
  }
  EXPECT_EQ(safePoints, s.robot->transits - s.robot->transitsWithoutSafePoint);
  expectSameScan(s.scan, reference.scan);
  EXPECT_EQ(arm.configuration(), arm.told.back().q);
}

TEST(ReadingsCsv, RoundTripIsBitExactAndMalformedLinesAreNamed) {
  PlaneSensor plane(12.0);
  RecordingSensor recorder(plane);
  CsfaPlanner planner(planeOptions(3.0, 12.0));
  drive(planner, recorder,
        {Eigen::Vector3d(0.1234567890123, -0.3, 0), Eigen::Vector3d(0.01, 0, 1).normalized(), -1});
  const auto dir = std::filesystem::temp_directory_path() / ("csfa_readings_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  writeReadingsCsv(dir / "readings.csv", recorder.log());
  const std::vector<ReadingRecord> back = readReadingsCsv(dir / "readings.csv");
  ASSERT_EQ(back.size(), recorder.log().size());
  bool noData = false;
  for (std::size_t i = 0; i < back.size(); ++i) {
    const ReadingRecord& a = recorder.log()[i];
    EXPECT_EQ(back[i].pose.origin, a.pose.origin) << i;
    EXPECT_EQ(back[i].pose.axis, a.pose.axis) << i;
    ASSERT_EQ(back[i].reading.has_value(), a.reading.has_value()) << i;
    noData = noData || !a.reading;
    if (a.reading) {
      EXPECT_EQ(back[i].reading->point, a.reading->point) << i;
    }
  }
  EXPECT_TRUE(noData);  // the rim of the square gave no-data lines too
  const std::string header =
      "index,origin_x,origin_y,origin_z,direction_x,direction_y,direction_z,result,point_x,point_y,point_z,"
      "normal_x,normal_y,normal_z\n";
  for (const auto& [body, expected] : std::vector<std::pair<std::string, std::string>>{
           {"0,0,0,30,0,0,-1,surface,0,0,0,0,0,0\n", "line 2: the normal is zero"},
           {"0,0,0,30,0,0,-1,surface,0,0,0,0,0,1\n1,0,0,nan,0,0,-1,no_data,,,,,,\n",
            "line 3: column 4 'nan'"},
           {"0,0,0,30,0,0,-1,maybe,,,,,,\n", "line 2: result 'maybe'"},
           {"0,0,0,30,0,0,-1,no_data\n", "line 2: expected 14"}}) {
    writeText(dir / "bad.csv", header + body);
    try {
      readReadingsCsv(dir / "bad.csv");
      ADD_FAILURE() << "accepted " << body;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace csfa
