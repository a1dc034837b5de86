// Probe orders (CsfaOptions::order): the path changes, the termination bound and the coverage do not.
#include <gtest/gtest.h>

#include <cmath>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/metrics/path_metrics.h"
#include "csfa/planner/csfa.h"
#include "csfa/scan/simulated_scan.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

using testing::planeOptions;
using testing::PlaneSensor;

ScanResult planeScan(ProbeOrder order, const Eigen::Vector3d& start) {
  PlaneSensor sensor(30.0);
  CsfaOptions o = planeOptions(3.0, 30.0);
  o.order = order;
  return testing::scanOnce(sensor, {start, Eigen::Vector3d::UnitZ()}, o);
}

TEST(ProbeOrder, ParsesNamesAndRejectsOthersNamingTheOption) {
  EXPECT_EQ(parseProbeOrder("lifo"), ProbeOrder::Lifo);
  EXPECT_EQ(parseProbeOrder("scanline"), ProbeOrder::Scanline);
  EXPECT_EQ(parseProbeOrder("shortest"), ProbeOrder::Shortest);
  EXPECT_EQ(toString(ProbeOrder::Shortest), "shortest");
  try {
    parseProbeOrder("zigzag");
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.option(), "order");
  }
}

TEST(ProbeOrder, PreferMustBeNonZeroAndNeedsAScanlineOrder) {
  CsfaOptions o = planeOptions(3.0, 30.0);
  o.prefer = Eigen::Vector3d::UnitX();
  EXPECT_THROW(validate(o), ParameterError);  // lifo has no rows
  o.order = ProbeOrder::Scanline;
  EXPECT_NO_THROW(validate(o));
  o.prefer = Eigen::Vector3d::Zero();
  try {
    validate(o);
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.option(), "prefer");
  }
}

TEST(ProbeOrder, ScanlineOnAFlatSquareIsAPureBoustrophedon) {
  // From the corner (-30, -30) the rows run along the frame's x = +X and advance along +Y.
  const ScanResult r = planeScan(ProbeOrder::Scanline, Eigen::Vector3d(-30, -30, 0));
  ASSERT_EQ(r.points.size(), 21u * 21u);
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const std::size_t row = i / 21, col = i % 21;
    const double x = row % 2 == 0 ? -30.0 + 3.0 * col : 30.0 - 3.0 * col;
    EXPECT_NEAR((r.points[i] - Eigen::Vector3d(x, -30.0 + 3.0 * row, 0)).norm(), 0.0, 1e-9) << i;
  }
  // Up to the last point every probe move is d, except the 20 row changes, each out beyond the row's
  // end, across (sqrt2 d), out beyond the next row's start and back (2 d). What is left after the last
  // point is the ring outside the first and last rows, boundary probes only.
  const PathMetrics m = pathMetrics(r, 3.0);
  EXPECT_EQ(m.boundaryProbes, 4u * 21u);
  std::size_t last = 0;
  for (std::size_t i = 0; i < r.probes.size(); ++i)
    if (r.probes[i].outcome == ProbeOutcome::Surface) last = i;
  std::size_t longer = 0;
  for (std::size_t i = 1; i <= last; ++i) {
    const double move = (r.probes[i].target - r.probes[i - 1].target).norm();
    EXPECT_LE(move, 6.0 + 1e-9) << i;
    if (move > 3.0 + 1e-9) ++longer;
  }
  EXPECT_EQ(longer, 2u * 20u);
  EXPECT_GT(r.probes.size() - last, 21u);  // the last row's outer ring, at least
}

TEST(ProbeOrder, LifoIsTheStackOrderAndTheOthersCutItsPath) {
  const ScanResult lifo = planeScan(ProbeOrder::Lifo, Eigen::Vector3d::Zero());
  const ScanResult line = planeScan(ProbeOrder::Scanline, Eigen::Vector3d::Zero());
  const ScanResult shortest = planeScan(ProbeOrder::Shortest, Eigen::Vector3d::Zero());
  EXPECT_NEAR((lifo.probes[1].target - Eigen::Vector3d(0, 3, 0)).norm(), 0.0, 1e-12);
  for (const ScanResult* r : {&line, &shortest}) {
    EXPECT_EQ(r->points.size(), lifo.points.size());
    EXPECT_EQ(r->probes.size(), lifo.probes.size());
  }
  const double lifoPath = pathMetrics(lifo, 3.0).pathLength;
  // Greedy nearest-first is not always shorter than the scanline's raster (it is not here, by 0.5 %),
  // but both cut the stack order's path.
  EXPECT_LT(pathMetrics(line, 3.0).pathLength, lifoPath);
  EXPECT_LT(pathMetrics(shortest, 3.0).pathLength, lifoPath);
}

SimulatedScan scanPiece(const std::string& piece, ProbeOrder order, bool online,
                        std::optional<Eigen::Vector3d> prefer = {}) {
  SimulatedScanOptions o;
  o.step = 3.0;
  if (online)
    o.online = true;
  else
    o.kappa = meshes::pieceInfo(piece).kappaMax;
  o.order = order;
  o.prefer = prefer;
  return simulateScan(meshes::makePiece(piece), o);
}

struct PieceCase {
  std::string piece;
  bool online;
};

class EveryOrder : public ::testing::TestWithParam<PieceCase> {};

TEST_P(EveryOrder, KeepsTheTerminationBoundAndTheCoverageOfLifo) {
  const PieceCase c = GetParam();
  const SimulatedScan lifo = scanPiece(c.piece, ProbeOrder::Lifo, c.online);
  for (ProbeOrder order : {ProbeOrder::Lifo, ProbeOrder::Scanline, ProbeOrder::Shortest}) {
    const SimulatedScan s = scanPiece(c.piece, order, c.online);
    EXPECT_FALSE(s.scan.budgetExhausted);
    EXPECT_LE(s.scan.probes.size(), s.scan.occupiedLeaves)
        << toString(order);  // every probe took a free cell
    EXPECT_NEAR(s.coverage.coverage, lifo.coverage.coverage, 0.001) << toString(order);
  }
}

INSTANTIATE_TEST_SUITE_P(Pieces, EveryOrder,
                         ::testing::Values(PieceCase{"flat_plate", false},
                                           PieceCase{"plate_with_cutout", false},
                                           PieceCase{"aerofoil", false}, PieceCase{"aerofoil", true},
                                           PieceCase{"plate_with_voids", true}),
                         [](const auto& info) {
                           return info.param.piece + (info.param.online ? "_online" : "_leaf");
                         });

// Share of the steps between consecutive points (moves of about d) that run along `axis` projected into
// the tangent plane, and share that run across it; the rest are oblique.
std::pair<double, double> alongAndAcross(const ScanResult& r, const Eigen::Vector3d& axis) {
  std::size_t steps = 0, along = 0, across = 0;
  for (std::size_t i = 1; i < r.points.size(); ++i) {
    const Eigen::Vector3d move = r.points[i] - r.points[i - 1];
    if (move.norm() > 1.2 * 3.0) continue;
    const Eigen::Vector3d& n = r.normals[i];
    const Eigen::Vector3d a = (axis - axis.dot(n) * n).normalized();
    const double c = std::abs(move.normalized().dot(a));
    ++steps;
    if (c > 0.98) ++along;
    if (c < 0.2) ++across;
  }
  return {double(along) / steps, double(across) / steps};
}

TEST(ProbeOrder, PreferKeepsRowsParallelToTheReferenceOnTheAerofoil) {
  // The aerofoil's span runs along Y; rows along the span, then rows along the chord (X).
  for (const Eigen::Vector3d& prefer : {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 0)}) {
    const SimulatedScan s = scanPiece("aerofoil", ProbeOrder::Scanline, false, prefer);
    const auto [along, across] = alongAndAcross(s.scan, prefer);
    EXPECT_GT(along, 0.85) << prefer.transpose();
    EXPECT_GT(along + across, 0.99) << prefer.transpose();
  }
}

TEST(ProbeOrder, PreferKeepsRowsParallelToTheAxisOfACylinder) {
  // The pipe's axis is X; the rows run along it, split at the hole.
  const SimulatedScan s = scanPiece("pipe_with_hole", ProbeOrder::Scanline, false, Eigen::Vector3d::UnitX());
  const auto [along, across] = alongAndAcross(s.scan, Eigen::Vector3d::UnitX());
  EXPECT_GT(along, 0.85);
  EXPECT_GT(along + across, 0.99);
}

}  // namespace
}  // namespace csfa
