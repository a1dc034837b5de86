// Checkpoint and resume (scan/checkpoint.h) in the library: every sensor's saved state continues its
// readings bit for bit; a scan stopped at several points and resumed gives the uninterrupted scan; a
// torn checkpoint write leaves the previous checkpoint valid; a damaged checkpoint is refused.
#include "csfa/scan/checkpoint.h"

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <random>
#include <sstream>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/raycast/embree_scene.h"
#include "csfa/scan/simulated_scan.h"
#include "csfa/sensor/sensor_model.h"
#include "csfa/sensor/tri_laser.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

namespace fs = std::filesystem;

// Poses over the bowl's inside (R 150 about the origin, opening up), axis near the outward-from-centre
// direction, at 26-34 mm from the surface: most read, some miss.
std::vector<SensorPose> posesInBowl(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<SensorPose> out;
  for (int i = 0; i < count; ++i) {
    Eigen::Vector3d d(0.4 * u(rng), 0.4 * u(rng), -1.0);
    d.normalize();
    const Eigen::Vector3d axis = (d + 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
    out.push_back({(150.0 - 30.0 - 4.0 * u(rng)) * d, axis});
  }
  return out;
}

bool same(const std::optional<Measurement>& a, const std::optional<Measurement>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a ||
         ((a->point.array() == b->point.array()).all() && (a->normal.array() == b->normal.array()).all());
}

class SensorState : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    mesh_ = new TriangleMesh(meshes::makePiece("bowl"));
    scene_ = new EmbreeScene(*mesh_);
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete mesh_;
  }
  static TriangleMesh* mesh_;
  static EmbreeScene* scene_;
};
TriangleMesh* SensorState::mesh_ = nullptr;
EmbreeScene* SensorState::scene_ = nullptr;

// A sensor restored from another's saved state reads what that one reads next, bit for bit, while a
// fresh sensor of the same options does not (the state is not empty).
TEST_F(SensorState, EverySensorRestoredFromASavedStateContinuesItsReadingsExactly) {
  const std::vector<SensorPose> poses = posesInBowl(400, 3);
  for (const std::string name : {"trilaser", "array:4", "line:10", "point"})
    for (const bool faults : {false, true}) {
      SCOPED_TRACE(name + (faults ? " with faults and robust" : ""));
      SensorModelOptions o;
      o.spec = parseSensorSpec(name);
      o.beams.noiseSigma = 0.05;
      o.beams.seed = 7;
      if (faults) {
        o.beams.faults.dropout = 0.05;
        o.beams.faults.outliers = 0.05;
        o.beams.faults.misalignDeg = 0.5;
        o.robust = true;
      }
      const auto first = makeSensor(*scene_, o);
      for (std::size_t i = 0; i < 200; ++i) first->measure(poses[i]);
      const std::string state = first->saveState();
      const auto restored = makeSensor(*scene_, o);
      const auto fresh = makeSensor(*scene_, o);
      restored->restoreState(state);
      std::size_t equal = 0, freshEqual = 0, readings = 0;
      for (std::size_t i = 200; i < poses.size(); ++i) {
        const auto a = first->measure(poses[i]);
        const auto b = restored->measure(poses[i]);
        const auto c = fresh->measure(poses[i]);
        readings += a.has_value();
        equal += same(a, b);
        freshEqual += a && c && same(a, c);
        EXPECT_EQ(first->lastVisitedPoses().size(), restored->lastVisitedPoses().size());
      }
      EXPECT_GT(readings, 50u);
      EXPECT_EQ(equal, poses.size() - 200);
      EXPECT_EQ(freshEqual, 0u);  // the noise stream had moved on: restoring it mattered
      EXPECT_EQ(first->rejectedReadings(), restored->rejectedReadings());
      EXPECT_EQ(first->remeasuredReadings(), restored->remeasuredReadings());
      EXPECT_EQ(first->saveState(), restored->saveState());
    }
}

TEST_F(SensorState, AStateOfAnotherSensorOrCutShortIsRefused) {
  SensorModelOptions tri, line;
  line.spec = parseSensorSpec("line:10");
  const auto a = makeSensor(*scene_, tri);
  const auto b = makeSensor(*scene_, line);
  const std::string state = a->saveState();
  EXPECT_THROW(b->restoreState(state), InputError);
  EXPECT_THROW(a->restoreState(state.substr(0, state.size() / 2)), InputError);
  EXPECT_THROW(a->restoreState(state + "x"), InputError);
  testing::PlaneSensor stateless(100.0);
  EXPECT_THROW(stateless.restoreState(state), InputError);
  EXPECT_NO_THROW(a->restoreState(state));
}

SimulatedScanOptions saddleScan() {
  SimulatedScanOptions o;
  o.step = 6.0;
  o.kappa = 0.0066667;
  o.evaluate = false;
  o.record = true;
  return o;
}

void expectSameScan(const SimulatedScan& a, const SimulatedScan& b) {
  ASSERT_EQ(a.scan.points.size(), b.scan.points.size());
  ASSERT_EQ(a.scan.probeCount(), b.scan.probeCount());
  for (std::size_t i = 0; i < a.scan.points.size(); ++i) {
    EXPECT_TRUE((a.scan.points[i].array() == b.scan.points[i].array()).all()) << i;
    EXPECT_TRUE((a.scan.normals[i].array() == b.scan.normals[i].array()).all()) << i;
  }
  for (std::size_t i = 0; i < a.scan.probeCount(); ++i)
    EXPECT_TRUE((a.scan.probe(i).target.array() == b.scan.probe(i).target.array()).all()) << i;
  EXPECT_EQ(a.readings.size(), b.readings.size());
  EXPECT_EQ(a.path.pathLength, b.path.pathLength);
  EXPECT_EQ(a.sensorMovesLength, b.sensorMovesLength);
  EXPECT_EQ(a.rejectedReadings, b.rejectedReadings);
}

// Stopped after `stop` probes, checkpointed every `every`, then resumed from what the folder holds.
// Stopped gracefully (the cancel flag, as SIGINT sets it: a last checkpoint keeps every probe) or, with
// !graceful, killed (an exception out of the drive loop: no last checkpoint).
SimulatedScan stopAndResume(const TriangleMesh& mesh, SimulatedScanOptions o, std::size_t every,
                            std::size_t stop, const fs::path& folder, bool graceful) {
  fs::remove_all(folder);
  fs::create_directories(folder);
  {
    std::atomic<bool> cancel{false};
    ScanCheckpoint checkpoint(folder, every, "run");
    checkpoint.afterReading = [&](std::size_t probes) {
      if (probes == stop && !graceful) throw std::runtime_error("killed");
      if (probes == stop) cancel = true;
    };
    o.cancel = &cancel;
    o.checkpoint = &checkpoint;
    if (graceful)
      EXPECT_TRUE(simulateScan(mesh, o).cancelled);
    else
      EXPECT_THROW(simulateScan(mesh, o), std::runtime_error);
    EXPECT_EQ(checkpoint.checkpointedProbes(), graceful ? stop : (stop - 1) / every * every);
  }
  Checkpoint read = readCheckpoint(folder);
  EXPECT_EQ(read.run, "run");
  ScanCheckpoint resumed(folder, every, read.run, std::move(read));
  o.cancel = nullptr;
  o.checkpoint = &resumed;
  return simulateScan(mesh, o);
}

TEST(Checkpoint, ScansStoppedAtSeveralPointsResumeToTheUninterruptedScan) {
  const TriangleMesh mesh = meshes::makePiece("saddle");
  const fs::path folder = testing::freshTempDir("checkpoint_library");
  for (const std::string sensor : {"trilaser", "point"}) {
    SimulatedScanOptions o = saddleScan();
    o.sensor.spec = parseSensorSpec(sensor);
    o.sensor.robust = sensor == "point";
    o.sensor.beams.faults.dropout = sensor == "point" ? 0.02 : 0.0;
    const SimulatedScan whole = simulateScan(mesh, o);
    ASSERT_GT(whole.scan.probeCount(), 3000u);
    for (const auto& [stop, last] :
         std::vector<std::pair<std::size_t, bool>>{{1, true}, {251, false}, {999, true}, {2600, false}}) {
      SCOPED_TRACE(sensor + " stopped at " + std::to_string(stop));
      expectSameScan(stopAndResume(mesh, o, 250, stop, folder, last), whole);
    }
  }
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A kill while the log is appended (extra bytes) or state.json.tmp is written: the previous checkpoint
// reads back whole, and a resumed run cuts the torn bytes off. Damaged committed bytes are refused.
TEST(Checkpoint, ATornWriteLeavesThePreviousCheckpointAndDamageIsRefused) {
  const TriangleMesh mesh = meshes::makePiece("saddle");
  const fs::path folder = testing::freshTempDir("checkpoint_torn");
  SimulatedScanOptions o = saddleScan();
  {
    ScanCheckpoint checkpoint(folder, 500, "run");
    checkpoint.afterReading = [&](std::size_t probes) {
      if (probes == 1200) throw std::runtime_error("killed");
    };
    o.checkpoint = &checkpoint;
    EXPECT_THROW(simulateScan(mesh, o), std::runtime_error);
  }
  const std::string log = slurp(folder / "readings.log"), state = slurp(folder / "state.json");
  std::ofstream(folder / "readings.log", std::ios::binary | std::ios::app) << std::string(77, '\x5a');
  std::ofstream(folder / "state.json.tmp", std::ios::binary) << state.substr(0, 100);
  Checkpoint read = readCheckpoint(folder);
  EXPECT_EQ(read.probes(), 1000u);
  {
    ScanCheckpoint resumed(folder, 500, "run", std::move(read));
    EXPECT_EQ(fs::file_size(folder / "readings.log"), log.size());  // the torn tail is gone
  }
  auto put = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(folder / name, std::ios::binary) << bytes;
  };
  std::string flipped = log;
  flipped[flipped.size() - 10] ^= 4;
  put("readings.log", flipped);
  EXPECT_THROW(readCheckpoint(folder), InputError);
  put("readings.log", log.substr(0, log.size() - 1));
  EXPECT_THROW(readCheckpoint(folder), InputError);
  put("readings.log", log);
  put("state.json", state.substr(0, state.size() - 20));
  EXPECT_THROW(readCheckpoint(folder), InputError);
  put("state.json", "{\"format\": \"csfa checkpoint 999\"}");
  EXPECT_THROW(readCheckpoint(folder), InputError);
  fs::remove(folder / "state.json");
  EXPECT_FALSE(hasCheckpoint(folder));
  EXPECT_THROW(readCheckpoint(folder), InputError);
  put("state.json", state);
  EXPECT_EQ(readCheckpoint(folder).probes(), 1000u);
  EXPECT_THROW(ScanCheckpoint(folder, 0, "run"), ParameterError);
}

}  // namespace
}  // namespace csfa
