// The compact probe records (planner/planner.h, ProbeList): size, exact round trip of every pose and
// measured point against what the sensor saw, and streamed scans equal to in-memory ones, file for file,
// with a bounded in-memory buffer.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "csfa/error.h"
#include "csfa/io/ply_format.h"
#include "csfa/io/scan_files.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

namespace fs = std::filesystem;

bool sameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0;
}

std::string bytes(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

SimulatedScanOptions plateScan(double step) {
  SimulatedScanOptions o;
  o.step = step;
  o.kappa = 0.0;
  o.evaluate = false;
  o.record = true;  // the readings are the oracle: the pose asked for and what came back
  return o;
}

// Every probe read back has exactly the pose the sensor was put at and the point it measured:
// readings[0] is the start placement, readings[k + 1] the reading of probe k.
void expectRoundTrip(const SimulatedScan& s, const std::string& what) {
  ASSERT_EQ(s.readings.size(), s.scan.probeCount() + 1) << what;
  std::size_t k = 0, surface = 0;
  for (const ProbeRecord& p : s.scan.probeRecords()) {
    const ReadingRecord& r = s.readings[k + 1];
    ASSERT_TRUE(sameBits(p.pose.origin, r.pose.origin)) << what << ": probe " << k;
    ASSERT_TRUE(sameBits(p.pose.axis, r.pose.axis)) << what << ": probe " << k;
    const ProbeRecord one = s.scan.probe(k);  // random access gives the same record
    ASSERT_TRUE(sameBits(one.target, p.target) && sameBits(one.pose.origin, p.pose.origin)) << what;
    if (p.outcome == ProbeOutcome::Surface) {
      ASSERT_TRUE(r.reading) << what << ": probe " << k;
      ASSERT_TRUE(sameBits(p.measured, r.reading->point)) << what << ": probe " << k;
      ASSERT_TRUE(sameBits(p.measured, s.scan.points[surface])) << what;  // points in probe order
      ++surface;
    }
    ++k;
  }
  EXPECT_EQ(surface, s.scan.points.size()) << what;
}

TEST(ProbeRecords, FitIn40Bytes) {
  static_assert(sizeof(CompactProbe) <= 40);
  EXPECT_LE(sizeof(CompactProbe), 40u);
  EXPECT_LT(sizeof(CompactProbe), sizeof(ProbeRecord));
}

TEST(ProbeRecords, RoundTripToTheSamePoseAndPointAndDeriveAlmostEveryPose) {
  const SimulatedScan s = simulateScan(meshes::flatPlate(200, 200, 5), plateScan(4.0));
  ASSERT_GT(s.scan.probeCount(), 2000u);
  expectRoundTrip(s, "plate");
  // Only the start's pose has no parent: every other one is derived from its parent's normal.
  EXPECT_EQ(s.scan.probeList.explicitPoses(), 1u);
  EXPECT_DOUBLE_EQ(s.scan.probeList.standoff(), TriLaserOptions().standoff);
}

TEST(ProbeRecords, PosesAPlannerDidNotDeriveAreKeptWhole) {
  // Crease retries tilt the sensor: those poses are not poseFor(target, parent normal), and must come
  // back as they were, as must the poses of a robot's motion policy.
  SimulatedScanOptions o = plateScan(3.0);
  o.kappa = meshes::pieceInfo("pipe_with_hole").kappaMax;
  o.creaseRetry = "on";
  const SimulatedScan creased = simulateScan(meshes::makePiece("pipe_with_hole"), o);
  ASSERT_FALSE(creased.scan.retries.empty());
  EXPECT_GT(creased.scan.probeList.explicitPoses(), 1u);
  expectRoundTrip(creased, "crease retries");

  SimulatedScanOptions r = plateScan(6.0);
  r.robot.model = "ur10e";
  r.robot.base = Eigen::Isometry3d(Eigen::Translation3d(-650.0, 0.0, -300.0));
  r.robot.motion.motionLimit = 0.02;
  expectRoundTrip(simulateScan(meshes::flatPlate(120, 120, 5), r), "robot");
}

TEST(ProbeRecords, StreamedScanWritesTheSameFilesWithABoundedBuffer) {
  const fs::path dir = testing::freshTempDir("probe_records_stream");
  const TriangleMesh plate = meshes::flatPlate(200, 200, 5);
  SimulatedScanOptions o = plateScan(3.0);
  o.record = false;
  const SimulatedScan memory = simulateScan(plate, o);
  const fs::path spill = dir / "spill";
  fs::create_directories(spill);
  o.stream = {100, spill.string()};
  const SimulatedScan streamed = simulateScan(plate, o);

  ASSERT_GT(memory.scan.probeCount(), 4000u);
  EXPECT_EQ(memory.scan.probeList.streamed(), 0u);
  EXPECT_EQ(streamed.scan.probeCount(), memory.scan.probeCount());
  EXPECT_GT(streamed.scan.probeList.streamed(), memory.scan.probeCount() - 100);
  // The in-memory buffer never held more than the limit, whatever the scan's size.
  EXPECT_LE(streamed.scan.probeList.maxInMemory(), 100u);
  EXPECT_LE(streamed.scan.probeList.inMemory(), 100u);
  // The file is unnamed: nothing shows in (or is left in) the folder.
  EXPECT_TRUE(fs::is_empty(spill));
  EXPECT_DOUBLE_EQ(streamed.path.pathLength, memory.path.pathLength);

  for (const auto& [name, s] : {std::pair{"memory", &memory}, std::pair{"streamed", &streamed}}) {
    const fs::path d = dir / name;
    fs::create_directories(d);
    writePathCsv(d / "path.csv", s->scan);
    writePathPly(d / "path.ply", s->scan, PlyFormat::Ascii);
    writePathPly(d / "path_binary.ply", s->scan, PlyFormat::Binary);
    writePointCloudPly(d / "points.ply", s->scan.points, s->scan.normals, PlyFormat::Binary);
  }
  for (const char* f : {"path.csv", "path.ply", "path_binary.ply", "points.ply"}) {
    const std::string a = bytes(dir / "memory" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == bytes(dir / "streamed" / f)) << f << " differs between streamed and in-memory";
  }
}

TEST(ProbeRecords, AFolderThatCannotHoldTheFileIsAnError) {
  ProbeList list;
  try {
    list.stream({10, "/nonexistent/csfa/folder"});
    FAIL() << "no error";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.option(), "stream_folder");
  }
}

}  // namespace
}  // namespace csfa
