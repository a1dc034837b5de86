// End-to-end scans of the paper's test pieces: the acceptance properties of the planner + sensor +
// memory + metrics together.
#include "csfa/scan/simulated_scan.h"

#include <gtest/gtest.h>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/planner/leaf_width.h"

namespace csfa {
namespace {

SimulatedScan scanPiece(const std::string& name, double step, std::optional<double> leaf = {}) {
  SimulatedScanOptions o;
  o.step = step;
  o.kappa = meshes::pieceInfo(name).kappaMax;
  o.leafWidth = leaf;
  return simulateScan(meshes::makePiece(name), o);
}

class CompletePiece : public ::testing::TestWithParam<std::string> {};

TEST_P(CompletePiece, Eq3LeafCoversAtLeast995Percent) {
  const SimulatedScan s = scanPiece(GetParam(), 3.0);
  EXPECT_GE(s.coverage.coverage, 0.995) << GetParam();
  EXPECT_LE(s.coverage.largestGap, 3.0) << GetParam();
  EXPECT_FALSE(s.scan.budgetExhausted);
  EXPECT_LE(s.scan.probeCount(), s.scan.occupiedLeaves);  // termination bound
  // Over-sampling is honest: at least the ideal raster's density where the part is covered.
  EXPECT_GT(s.coverage.overSampling, 0.8);
}

INSTANTIATE_TEST_SUITE_P(PaperPieces, CompletePiece,
                         ::testing::Values("flat_plate", "plate_with_voids", "plate_with_cutout", "sphere",
                                           "bowl", "pipe_with_hole", "aerofoil", "doubly_curved_aerofoil",
                                           "saddle"));

TEST(Fig10Aliasing, WideLeafStopsEarlyOnTheBowlWhileEq3Completes) {
  // Bowl R = 150 mm at d = 1 mm (Fig. 10). A leaf of 1.5 d holds the point before and after a step:
  // every hypothesis aliases and the scan dies near its start.
  const SimulatedScan wide = scanPiece("bowl", 1.0, 1.5);
  EXPECT_LT(wide.coverage.coverage, 0.05);
  EXPECT_GT(wide.scan.aliased, 0u);
  EXPECT_LT(wide.scan.points.size(), 1000u);

  const SimulatedScan eq3 = scanPiece("bowl", 1.0);
  EXPECT_NEAR(eq3.leafWidth, leafWidthForCurvature(1.0, 1.0 / 150.0), 1e-12);
  EXPECT_GE(eq3.coverage.coverage, 0.995);
  EXPECT_LE(eq3.coverage.largestGap, 1.0);
}

TEST(SimulatedScan, NoisyFlatPlateIsNotSplitAcrossALeafBoundary) {
  // Regression: PCL centres its leaf grid on the workspace box, which the default reach makes
  // symmetric about the plate's plane z = 0; sensor noise then put the plate's points on both sides of a
  // leaf boundary and repeat visits stopped aliasing (over-sampling 1.36 where the noise-free scan gives
  // 0.91). With the grid phase shifted off round coordinates the noisy scan matches the noise-free one.
  auto run = [](double noise) {
    SimulatedScanOptions o;
    o.step = 3.0;
    o.kappa = 0.0;
    o.sensor.beams.noiseSigma = noise;
    return simulateScan(meshes::makePiece("flat_plate"), o);
  };
  const SimulatedScan noisy = run(0.01), exact = run(0.0);
  EXPECT_GE(noisy.coverage.coverage, 0.995);
  EXPECT_LT(noisy.coverage.overSampling, 1.05 * exact.coverage.overSampling);
}

TEST(SimulatedScan, NoFalseBoundariesInsideAPlate) {
  // Regression: beams landing on an edge shared by two triangles slipped between them (Embree without
  // its robust flag) and gave boundary probes in the middle of the plate. Every boundary probe of a flat
  // plate must lie within a beam radius plus a step of its rim.
  SimulatedScanOptions o;
  o.step = 3.0;
  o.kappa = 0.0;
  o.evaluate = false;
  for (const char* piece : {"flat_plate", "plate_with_cutout"}) {
    const TriangleMesh mesh = meshes::makePiece(piece);
    const SimulatedScan s = simulateScan(mesh, o);
    std::vector<Eigen::Vector3d> boundary;
    for (const auto& p : s.scan.probeRecords())
      if (p.outcome == ProbeOutcome::Boundary) boundary.push_back(p.target);
    ASSERT_FALSE(boundary.empty());
    const double reach = o.sensor.beams.beamRadius + o.step + 0.1;
    const std::vector<double> rim = distancesToBoundary(mesh, boundary, reach);
    for (std::size_t i = 0; i < boundary.size(); ++i)
      EXPECT_LE(rim[i], reach) << piece << ": boundary probe at " << boundary[i].transpose();
  }
}

TEST(SimulatedScan, SameSeedSameScanOtherSeedOtherNoise) {
  auto run = [](std::uint64_t seed) {
    SimulatedScanOptions o;
    o.step = 3.0;
    o.kappa = 1.0 / 150.0;
    o.sensor.beams.seed = seed;
    o.evaluate = false;
    return simulateScan(meshes::makePiece("saddle"), o).scan;
  };
  const ScanResult a = run(5), b = run(5), c = run(6);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]);
  bool differs = a.points.size() != c.points.size();
  for (std::size_t i = 0; !differs && i < a.points.size(); ++i) differs = a.points[i] != c.points[i];
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace csfa

namespace csfa {
namespace {

class OnlinePiece : public ::testing::TestWithParam<std::string> {};

TEST_P(OnlinePiece, NoCurvatureInputCoversAtRasterDensity) {
  // The online mode's targets: coverage >= 99.9 %, no gap wider than 1.5 d, over-sampling <= 1.2,
  // with neither --kappa nor the mesh's curvature.
  SimulatedScanOptions o;
  o.step = 3.0;
  o.online = true;
  const SimulatedScan s = simulateScan(meshes::makePiece(GetParam()), o);
  EXPECT_GE(s.coverage.coverage, 0.999) << GetParam();
  EXPECT_LE(s.coverage.largestGap, 1.5 * o.step) << GetParam();
  EXPECT_LE(s.coverage.overSampling, 1.2) << GetParam();
  EXPECT_LE(s.scan.probeCount(), s.scan.occupiedLeaves + s.scan.boundaryProbes);
}

INSTANTIATE_TEST_SUITE_P(CurvedPieces, OnlinePiece,
                         ::testing::Values("bowl", "sphere", "saddle", "doubly_curved_aerofoil",
                                           "pipe_with_hole", "plate_with_voids"));

TEST(OnlineMode, RefusesCurvatureInputs) {
  SimulatedScanOptions o;
  o.online = true;
  o.kappa = 0.01;
  EXPECT_THROW(simulateScan(meshes::makePiece("saddle"), o), ParameterError);
}

}  // namespace
}  // namespace csfa
