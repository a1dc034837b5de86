// Probe orders (CsfaOptions::order): the path changes, the termination bound and the coverage do not.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <tuple>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/metrics/path_metrics.h"
#include "csfa/planner/csfa.h"
#include "csfa/scan/simulated_scan.h"
#include "planner/internal/open_list.h"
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
  for (std::size_t i = 0; i < r.probeCount(); ++i)
    if (r.probe(i).outcome == ProbeOutcome::Surface) last = i;
  std::size_t longer = 0;
  for (std::size_t i = 1; i <= last; ++i) {
    const double move = (r.probe(i).target - r.probe(i - 1).target).norm();
    EXPECT_LE(move, 6.0 + 1e-9) << i;
    if (move > 3.0 + 1e-9) ++longer;
  }
  EXPECT_EQ(longer, 2u * 20u);
  EXPECT_GT(r.probeCount() - last, 21u);  // the last row's outer ring, at least
}

TEST(ProbeOrder, LifoIsTheStackOrderAndTheOthersCutItsPath) {
  const ScanResult lifo = planeScan(ProbeOrder::Lifo, Eigen::Vector3d::Zero());
  const ScanResult line = planeScan(ProbeOrder::Scanline, Eigen::Vector3d::Zero());
  const ScanResult shortest = planeScan(ProbeOrder::Shortest, Eigen::Vector3d::Zero());
  EXPECT_NEAR((lifo.probe(1).target - Eigen::Vector3d(0, 3, 0)).norm(), 0.0, 1e-12);
  for (const ScanResult* r : {&line, &shortest}) {
    EXPECT_EQ(r->points.size(), lifo.points.size());
    EXPECT_EQ(r->probeCount(), lifo.probeCount());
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

// d = 3 mm, --online, the shortest order; with the UR10e at `base` when given (defined below).
SimulatedScanOptions shortestOnline(std::optional<Eigen::Vector3d> base = std::nullopt);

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
    EXPECT_LE(s.scan.probeCount(), s.scan.occupiedLeaves) << toString(order);  // every probe took a free cell
    EXPECT_NEAR(s.coverage.coverage, lifo.coverage.coverage, 0.001) << toString(order);
  }
  if (!c.online) return;  // the staggered rows need the lattice's cell
  SimulatedScanOptions o = shortestOnline();
  o.staggerRows = true;
  const SimulatedScan s = simulateScan(meshes::makePiece(c.piece), o);
  EXPECT_FALSE(s.scan.budgetExhausted);
  EXPECT_LE(s.scan.probeCount(), s.scan.occupiedLeaves) << "staggered";
  EXPECT_NEAR(s.coverage.coverage, lifo.coverage.coverage, 0.001) << "staggered";
}

INSTANTIATE_TEST_SUITE_P(Pieces, EveryOrder,
                         ::testing::Values(PieceCase{"flat_plate", false},
                                           PieceCase{"plate_with_cutout", false},
                                           PieceCase{"aerofoil", false}, PieceCase{"aerofoil", true},
                                           PieceCase{"plate_with_voids", true},
                                           PieceCase{"saddle", true},           // shortest: saddle rows
                                           PieceCase{"pipe_with_hole", true}),  // shortest: turned rows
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

// Share of the probes' moves of about one step (d = 3 mm) that run along unit `axis` (cos > 0.98).
double shareAlong(const ScanResult& r, const Eigen::Vector3d& axis) {
  std::size_t steps = 0, along = 0;
  for (std::size_t i = 1; i < r.probeCount(); ++i) {
    const Eigen::Vector3d move = r.probe(i).target - r.probe(i - 1).target;
    if (move.norm() > 1.2 * 3.0) continue;
    ++steps;
    if (std::abs(move.normalized().dot(axis)) > 0.98) ++along;
  }
  return double(along) / double(steps);
}

TEST(ProbeOrder, ShortestRowsRunAcrossTheGivenDirection) {
  // On the plane (normal z) the tangent frame is x = X, y = Y: rows along Y by default, as lifo's stack
  // runs, and along whichever axis is more nearly perpendicular to rowsAcross.
  PlaneSensor sensor(30.0);
  for (const auto& [across, rows] :
       {std::pair<std::optional<Eigen::Vector3d>, Eigen::Vector3d>{std::nullopt, Eigen::Vector3d::UnitY()},
        {Eigen::Vector3d(1, 0.2, 0), Eigen::Vector3d::UnitY()},
        {Eigen::Vector3d(0.2, -1, 0.5), Eigen::Vector3d::UnitX()}}) {
    CsfaOptions o = planeOptions(3.0, 30.0);
    o.order = ProbeOrder::Shortest;
    o.rowsAcross = across;
    const ScanResult r = testing::scanOnce(sensor, {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}, o);
    // 10 probes per row of the 30 mm square: one move in ten changes rows.
    EXPECT_GT(shareAlong(r, rows), 0.75) << rows.transpose();
    EXPECT_LT(shareAlong(r, rows.cross(Eigen::Vector3d::UnitZ())), 0.25) << rows.transpose();
  }
  CsfaOptions o = planeOptions(3.0, 30.0);
  o.order = ProbeOrder::Shortest;
  o.rowsAcross = Eigen::Vector3d(0, std::nan(""), 0);
  try {
    validate(o);
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.option(), "rows_across");
  }
}

// The shortest order online at d = 3 mm, with the UR10e at `base` when one is given.
SimulatedScanOptions shortestOnline(std::optional<Eigen::Vector3d> base) {
  SimulatedScanOptions o;
  o.step = 3.0;
  o.online = true;
  o.order = ProbeOrder::Shortest;
  if (base) {
    o.robot.model = "ur10e";
    o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(*base));
  }
  return o;
}

TEST(ProbeOrder, WithARobotTheShortestRowsRunAroundItsBase) {
  // The base joint sweeps rows normal to the horizontal direction from the base to the part: a base on
  // -X gives rows along Y, a base on -Y rows along X, and --prefer still decides when given.
  SimulatedScanOptions o = shortestOnline(Eigen::Vector3d::Zero());  // base set per case below
  const TriangleMesh plate = meshes::makePiece("flat_plate");
  for (const auto& [base, rows] : {std::pair{Eigen::Vector3d(-650, 0, -300), Eigen::Vector3d::UnitY()},
                                   std::pair{Eigen::Vector3d(0, -700, -300), Eigen::Vector3d::UnitX()}}) {
    o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(base));
    const SimulatedScan s = simulateScan(plate, o);
    EXPECT_GT(shareAlong(s.scan, rows), 0.8) << base.transpose();
    EXPECT_LT(shareAlong(s.scan, rows.cross(Eigen::Vector3d::UnitZ())), 0.2) << base.transpose();
  }
  o.prefer = Eigen::Vector3d::UnitX();  // base still on -Y: rows along the preferred X
  EXPECT_GT(shareAlong(simulateScan(plate, o).scan, Eigen::Vector3d::UnitX()), 0.8);
  o.prefer = Eigen::Vector3d::UnitY();
  EXPECT_GT(shareAlong(simulateScan(plate, o).scan, Eigen::Vector3d::UnitY()), 0.8);
}

// The longest run of consecutive one-step moves that turn the same way about `axis` (through the
// origin), in moves.
std::size_t longestTurnRun(const ScanResult& r, const Eigen::Vector3d& axis, double step) {
  std::size_t longest = 0, run = 0;
  int sense = 0;
  for (std::size_t i = 1; i < r.probeCount(); ++i) {
    const Eigen::Vector3d p = r.probe(i - 1).target, move = r.probe(i).target - p;
    const double turn = p.cross(move).dot(axis);
    if (move.norm() > 1.2 * step || std::abs(turn) < 0.5 * step * p.cross(axis).norm()) continue;
    const int s = turn > 0.0 ? 1 : -1;
    run = s == sense ? run + 1 : 1;
    sense = s;
    longest = std::max(longest, run);
  }
  return longest;
}

TEST(ProbeOrder, ShortestRunsClosedRowsInTurnBothWaysRound) {
  // On a sphere the shortest order's first rows are closed rings round one axis. A ring that comes
  // round to its own start is followed by one that runs back, as a raster's rows do; were they all run
  // the same way round, an arm following them would wind a joint one turn further per ring.
  const double radius = 40.0, step = 3.0;
  SimulatedScanOptions o;
  o.step = step;
  o.online = true;
  o.order = ProbeOrder::Shortest;
  o.probeBudget = 250;  // the first three rings, about 84 steps each
  const SimulatedScan s = simulateScan(meshes::sphere(radius), o);
  const Eigen::Vector3d start = s.scan.probe(0).target, next = s.scan.probe(1).target;
  const Eigen::Vector3d axis = start.cross(next - start).normalized();  // the first ring's
  const double ring = 2.0 * 3.141592653589793 * radius / step;
  const std::size_t longest = longestTurnRun(s.scan, axis, step);
  EXPECT_GT(longest, std::size_t(0.6 * ring));  // the rings are there, round this axis
  EXPECT_LT(longest, std::size_t(1.3 * ring));  // and none runs on into the next the same way
}

TEST(ProbeOrder, ShortestProbesTheRimsOfVoidsAsItPasses) {
  // A neighbour within a step of a probe that read nothing counts as not free, so the hypotheses on a
  // void's rim are taken while the rows pass them, not fetched at the end by long moves: the moves
  // longer than 2d that end at a no-data probe are under 1 % of the path (2.1 % when the void counted
  // as free ground).
  const SimulatedScan s = scanPiece("plate_with_voids", ProbeOrder::Shortest, true);
  double path = 0.0, toNoData = 0.0;
  for (std::size_t i = 1; i < s.scan.probeCount(); ++i) {
    const double move = (s.scan.probe(i).target - s.scan.probe(i - 1).target).norm();
    path += move;
    if (move > 2.0 * 3.0 && s.scan.probe(i).outcome != ProbeOutcome::Surface) toNoData += move;
  }
  EXPECT_LT(toNoData, 0.01 * path);
  EXPECT_GT(s.scan.boundaryProbes, 100u);  // the voids' rims were probed
}

// Steps of one d from a reading to the next probe's target (the pushes the order took in turn), split
// by whether they run along world `rows` (the row steps) or across: the share of the row steps that keep
// to a plane normal to `across` (|step . across| under 2 % of d).
double rowStepsOnSections(const ScanResult& r, const Eigen::Vector3d& rows, const Eigen::Vector3d& across,
                          double step) {
  std::size_t rowSteps = 0, onSection = 0, point = 0;
  std::optional<Eigen::Vector3d> last;  // the last probe's reading
  for (std::size_t i = 0; i < r.probeCount(); ++i) {
    const ProbeRecord p = r.probe(i);
    if (last) {
      const Eigen::Vector3d move = p.target - *last;
      if (std::abs(move.norm() - step) < 1e-6 * step &&
          std::abs(move.dot(rows)) > std::abs(move.dot(across))) {
        ++rowSteps;
        if (std::abs(move.dot(across)) < 0.02 * step) ++onSection;
      }
    }
    last.reset();
    if (p.outcome == ProbeOutcome::Surface) last = r.points[point++];
  }
  return rowSteps ? double(onSection) / double(rowSteps) : 0.0;
}

SimulatedScan saddleScan(const TriangleMesh& mesh, bool saddleRows, double noise = 0.01) {
  SimulatedScanOptions o = shortestOnline();
  o.saddleRows = saddleRows;
  o.sensor.beams.noiseSigma = noise;
  return simulateScan(mesh, o);
}

TEST(ProbeOrder, ShortestRowsKeepToPlaneSectionsOnASaddle) {
  // z = (x^2 - y^2) / 300: the frame's rows are the sections x = const or y = const only while the
  // frame keeps one basis vector; past the diagonals |n_x| = |n_y| they bend off them by up to 0.1 d
  // per step. Saddle rows keep to the plane section the rows had where the ground first measured
  // saddle-shaped (the first row's, near the centre).
  const TriangleMesh saddle = meshes::makePiece("saddle");
  const SimulatedScan on = saddleScan(saddle, true), off = saddleScan(saddle, false);
  EXPECT_GT(on.scan.sectionRowPoints, 9 * on.scan.points.size() / 10);  // negative K everywhere
  EXPECT_EQ(off.scan.sectionRowPoints, 0u);
  // The first rows run along world x or y, whichever the start's frame gave.
  const Eigen::Vector3d first = on.scan.probe(1).target - on.scan.probe(0).target;
  const bool alongY = std::abs(first.y()) > std::abs(first.x());
  const Eigen::Vector3d rows = alongY ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d across = alongY ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const double withRule = rowStepsOnSections(on.scan, rows, across, 3.0);
  const double without = rowStepsOnSections(off.scan, rows, across, 3.0);
  EXPECT_GT(withRule, 0.95);
  EXPECT_LT(without, 0.8);
  EXPECT_NEAR(on.coverage.coverage, off.coverage.coverage, 0.001);
}

TEST(ProbeOrder, SaddleRowsAreOffOnGroundWithoutCurvaturesOfOppositeSigns) {
  // Bowl and sphere (positive K) and a plate under ten times the default range noise: their rows
  // follow the tangent frame exactly as without the rule. On the pipe (K = 0) only a few points pass
  // the test (5 of 11 868). The torus is
  // saddle-shaped on its inner side only (K < 0 on 37 % of its area, less where the section's tangent
  // is poor).
  for (const char* piece : {"bowl", "sphere"}) {
    const TriangleMesh mesh = meshes::makePiece(piece);
    EXPECT_EQ(saddleScan(mesh, true).scan.sectionRowPoints, 0u) << piece;
  }
  const SimulatedScan pipe = saddleScan(meshes::makePiece("pipe_with_hole"), true);
  EXPECT_LT(pipe.scan.sectionRowPoints, pipe.scan.points.size() / 100);
  const SimulatedScan noisy = saddleScan(meshes::makePiece("flat_plate"), true, 0.1);
  EXPECT_EQ(noisy.scan.sectionRowPoints, 0u);
  const SimulatedScan torus = saddleScan(meshes::makePiece("torus"), true);
  const double share = double(torus.scan.sectionRowPoints) / double(torus.scan.points.size());
  EXPECT_GT(share, 0.15);
  EXPECT_LT(share, 0.45);
}

TEST(ProbeOrder, ShortestRowsTurnOntoACylindersAxis) {
  // With the UR10e on -X the first row runs round the base (along Y): round the pipe, whose axis is X.
  // At the first row change the surface measures flatter across the rows (along the axis: 0) than along
  // them (1/60 mm^-1), so the rows turn to run along the axis; without the rule they stay rings.
  SimulatedScanOptions o = shortestOnline(Eigen::Vector3d(-650, 0, -300));
  const TriangleMesh pipe = meshes::makePiece("pipe_with_hole");
  const SimulatedScan turned = simulateScan(pipe, o);
  o.flatterRows = false;
  o.armRows = false;  // (the default) the arm rows alone turn them too (ArmRowsTurnWhere...)
  const SimulatedScan rings = simulateScan(pipe, o);
  EXPECT_TRUE(turned.scan.rowsTurned);
  EXPECT_FALSE(rings.scan.rowsTurned);
  EXPECT_GT(shareAlong(turned.scan, Eigen::Vector3d::UnitX()), 0.8);
  EXPECT_LT(shareAlong(rings.scan, Eigen::Vector3d::UnitX()), 0.2);
  EXPECT_NEAR(turned.coverage.coverage, rings.coverage.coverage, 0.001);
  // The arm turns its wrist round the pipe once per row change instead of once per ring step.
  ASSERT_TRUE(turned.robot && rings.robot);
  EXPECT_LT(turned.robot->totalSeconds(), rings.robot->totalSeconds());
}

TEST(ProbeOrder, ShortestRowsStayWhereTheGroundBendsAlikeBothWays) {
  // Plates (no curvature), the bowl and the sphere (the same both ways) and the saddle (the same size,
  // opposite signs): the rows keep their first direction.
  for (const char* piece : {"flat_plate", "bowl", "sphere", "saddle"}) {
    const SimulatedScan s = scanPiece(piece, ProbeOrder::Shortest, true);
    EXPECT_FALSE(s.scan.rowsTurned) << piece;
  }
}

SimulatedScan armScan(const std::string& piece, bool armRows) {
  SimulatedScanOptions o = shortestOnline(Eigen::Vector3d(-650, 0, -300));
  o.armRows = armRows;
  o.flatterRows = false;  // so that only the arm rows can turn the rows
  return simulateScan(meshes::makePiece(piece), o);
}

TEST(ProbeOrder, ArmRowsTurnWhereTheStepAcrossCostTheArmLess) {
  // UR10e on -X. The bowl's first row runs from its bottom up the wall at +Y, where the tool's axis
  // nears the wrist's joint axes: each step up there tilts the tool about the axis the wrist turns
  // slowly about, and the step across along the rim cost the arm half of the row's mean step. The
  // pipe's first row runs round it: the wrist turns at every step, the step along the axis does not
  // turn it. On the plate the two cost the arm alike.
  for (const char* piece : {"bowl", "pipe_with_hole"}) {
    EXPECT_TRUE(armScan(piece, true).scan.rowsTurned) << piece;
    EXPECT_FALSE(armScan(piece, false).scan.rowsTurned) << piece;
  }
  EXPECT_FALSE(armScan("flat_plate", true).scan.rowsTurned);
  // The pipe turned onto its axis: the arm no longer turns its wrist round it at every step.
  const SimulatedScan pipe = armScan("pipe_with_hole", true);
  EXPECT_GT(shareAlong(pipe.scan, Eigen::Vector3d::UnitX()), 0.8);
  const SimulatedScan rings = armScan("pipe_with_hole", false);
  ASSERT_TRUE(pipe.robot && rings.robot);
  EXPECT_LT(pipe.robot->totalSeconds(), rings.robot->totalSeconds());
  EXPECT_NEAR(pipe.coverage.coverage, rings.coverage.coverage, 0.001);
}

// The shortest order's --online scan of `piece` with the row rule `rule` set to `on` (the UR10e at `base`
// when given).
SimulatedScan ruleScan(bool PlannerSetup::*rule, const std::string& piece, bool on,
                       std::optional<Eigen::Vector3d> base = std::nullopt) {
  SimulatedScanOptions o = shortestOnline(base);
  o.*rule = on;
  return simulateScan(meshes::makePiece(piece), o);
}
SimulatedScan parallelScan(const std::string& piece, bool on, std::optional<Eigen::Vector3d> base = {}) {
  return ruleScan(&PlannerSetup::parallelRows, piece, on, base);
}

TEST(ProbeOrder, ParallelRowsLeaveFewerProbesOnABowlWithTheSameCoverage) {
  // The bowl's rows follow the tangent frame's axes without the rule, turn with them and crowd where
  // they meet: the crowded rows are cut short and their leftovers probed again beside them. Parallel
  // to the first row, they lie a step apart over the whole bowl.
  const SimulatedScan parallel = parallelScan("bowl", true), frame = parallelScan("bowl", false);
  // Measured: 14 681 against 15 228 probes.
  EXPECT_LT(double(parallel.scan.probeCount()), 0.97 * double(frame.scan.probeCount()));
  EXPECT_NEAR(parallel.coverage.coverage, frame.coverage.coverage, 0.001);
}

TEST(ProbeOrder, ParallelRowsKeepTheFramesAxisOnFlatGround) {
  // Within 2 degrees of the frame's axis the axis is kept: the plates scan probe for probe as without
  // the rule.
  for (const char* piece : {"flat_plate", "plate_with_voids"}) {
    const SimulatedScan parallel = parallelScan(piece, true), frame = parallelScan(piece, false);
    ASSERT_EQ(parallel.scan.probeCount(), frame.scan.probeCount()) << piece;
    for (std::size_t i = 0; i < parallel.scan.probeCount(); ++i)
      ASSERT_EQ(parallel.scan.probe(i).target, frame.scan.probe(i).target) << piece << " probe " << i;
  }
}

TEST(ProbeOrder, ParallelRowsShortenTheRobotsScanOfABowl) {
  // With the UR10e on -X: fewer probes and level rows across the bowl.
  const Eigen::Vector3d base(-650, 0, -300);
  const SimulatedScan parallel = parallelScan("bowl", true, base), frame = parallelScan("bowl", false, base);
  ASSERT_TRUE(parallel.robot && frame.robot);
  // Measured: 2810 s against 2951 s.
  EXPECT_LT(parallel.robot->totalSeconds(), 0.98 * frame.robot->totalSeconds());
  EXPECT_NEAR(parallel.coverage.coverage, frame.coverage.coverage, 0.001);
}

SimulatedScan staggerScan(const std::string& piece, bool on, std::optional<Eigen::Vector3d> base = {}) {
  return ruleScan(&PlannerSetup::staggerRows, piece, on, base);
}

// How many of the points within `inner` mm of the plate's middle (in x and y) have exactly `along`
// others within 1.05 d and `across` others between 1.25 d and 1.35 d, as a share of those points.
double shareWithNeighbours(const ScanResult& r, double inner, std::size_t along, std::size_t across) {
  const double d = 3.0;
  std::size_t inside = 0, matching = 0;
  for (const Eigen::Vector3d& p : r.points) {
    if (std::abs(p.x()) > inner || std::abs(p.y()) > inner) continue;
    ++inside;
    std::size_t nearer = 0, beside = 0;
    for (const Eigen::Vector3d& q : r.points) {
      const double distance = (q - p).norm();
      if (distance > 0.0 && distance <= 1.05 * d) ++nearer;
      if (distance >= 1.25 * d && distance <= 1.35 * d) ++beside;
    }
    if (nearer == along && beside == across) ++matching;
  }
  return inside ? double(matching) / double(inside) : 0.0;
}

TEST(ProbeOrder, StaggeredRowsLieOnAStaggeredLatticeOnFlatGround) {
  // Away from the edges every point has its two row neighbours a step away and four in the rows beside
  // it sqrt(1.2^2 + 1/4) d = 1.30 d away; on lifo's d x d lattice it has four a step away and none there.
  const SimulatedScan staggered = staggerScan("flat_plate", true), square = staggerScan("flat_plate", false);
  EXPECT_GT(shareWithNeighbours(staggered.scan, 60.0, 2, 4), 0.9);
  EXPECT_LT(shareWithNeighbours(square.scan, 60.0, 2, 4), 0.1);
}

TEST(ProbeOrder, StaggeredRowsTakeFewerProbesForTheSameCoverageOnFlatGround) {
  // The staggered lattice holds 1 / 1.2 of the square one's points per area; between its rows no point
  // lies farther than 0.704 d from a probe (the square's 0.707 d). Beside an edge along the rows the
  // last row can stop up to 1.2 d short (the next one read nothing): there the gap is wider (measured on
  // the cut-out plate: 2.97 mm against 2.47 mm at d = 3 mm), within the coverage's reach of d.
  for (const char* piece : {"flat_plate", "plate_with_cutout"}) {
    const SimulatedScan staggered = staggerScan(piece, true), square = staggerScan(piece, false);
    EXPECT_LT(double(staggered.scan.probeCount()), 0.9 * double(square.scan.probeCount())) << piece;
    EXPECT_NEAR(staggered.coverage.coverage, square.coverage.coverage, 0.001) << piece;
  }
}

TEST(ProbeOrder, StaggeredRowsShortenTheRobotsScan) {
  // The robot's time follows its probes: each is a small move and a dwell.
  const Eigen::Vector3d base(-650, 0, -300);
  for (const char* piece : {"flat_plate", "bowl"}) {
    const SimulatedScan staggered = staggerScan(piece, true, base), square = staggerScan(piece, false, base);
    ASSERT_TRUE(staggered.robot && square.robot) << piece;
    EXPECT_LT(staggered.robot->totalSeconds(), 0.95 * square.robot->totalSeconds()) << piece;
    EXPECT_NEAR(staggered.coverage.coverage, square.coverage.coverage, 0.001) << piece;
  }
}

// A scan of the flat plate with `o` is refused, naming `option`.
void expectRefused(const SimulatedScanOptions& o, const std::string& option, const std::string& why) {
  try {
    simulateScan(meshes::makePiece("flat_plate"), o);
    ADD_FAILURE() << why << ": accepted";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.option(), option) << why;
  }
}

TEST(ProbeOrder, ArmRowsNeedTheShortestOrderWithoutPreferAndARobot) {
  const auto rejects = [](SimulatedScanOptions o, const std::string& why) {
    o.armRows = true;
    expectRefused(o, "arm_rows", why);
  };
  SimulatedScanOptions o = shortestOnline(Eigen::Vector3d(-650, 0, -300));
  o.order = ProbeOrder::Lifo;
  rejects(o, "lifo");
  o = shortestOnline(Eigen::Vector3d(-650, 0, -300));
  o.prefer = Eigen::Vector3d::UnitX();
  rejects(o, "prefer");
  rejects(shortestOnline(), "no robot");
}

// A rule of the shortest order on the lattice of rows, switched on by `on`, is refused naming `option`
// with lifo, with scanline and with a leaf under d / sqrt(2); and with each of `alsoRefused`.
void expectLatticeRuleRefused(const std::function<void(SimulatedScanOptions&)>& on, const std::string& option,
                              const std::vector<std::pair<std::string, SimulatedScanOptions>>& alsoRefused) {
  const auto rejects = [&](SimulatedScanOptions o, const std::string& why) {
    on(o);
    expectRefused(o, option, why);
  };
  SimulatedScanOptions o = shortestOnline();
  o.order = ProbeOrder::Lifo;
  rejects(o, "lifo");
  o.order = ProbeOrder::Scanline;
  rejects(o, "scanline");
  o = shortestOnline();
  o.online = false;
  o.leafWidth = 1.0;  // below d / sqrt(2) = 2.12 mm
  rejects(o, "a 1 mm leaf");
  for (const auto& [why, refused] : alsoRefused) rejects(refused, why);
}

TEST(ProbeOrder, ParallelRowsNeedTheShortestOrderWithoutPreferAndALatticeCell) {
  SimulatedScanOptions prefer = shortestOnline();
  prefer.prefer = Eigen::Vector3d::UnitX();
  expectLatticeRuleRefused([](SimulatedScanOptions& o) { o.parallelRows = true; }, "parallel_rows",
                           {{"prefer", prefer}});
}

TEST(ProbeOrder, StaggeredRowsNeedTheShortestOrderALatticeCellAndNoCreaseRetries) {
  SimulatedScanOptions retries = shortestOnline();
  retries.creaseRetry = "on";
  expectLatticeRuleRefused([](SimulatedScanOptions& o) { o.staggerRows = true; }, "stagger_rows",
                           {{"crease retries", retries}});
}

// The shortest order's step as it was first written, over a std::deque: the oracle for the open list.
std::vector<Hypothesis> referenceNearestToTop(std::deque<Hypothesis>& open, const Eigen::Vector3d& last,
                                              const std::function<bool(const Eigen::Vector3d&)>& occupied) {
  std::vector<char> taken(open.size(), 0);
  std::size_t best = open.size();
  double bestDistance = std::numeric_limits<double>::infinity();
  for (std::size_t i = open.size(); i-- > 0;) {
    const double distance = (open[i].point - last).norm();
    if (!(distance < bestDistance)) continue;
    if (occupied(open[i].point)) {
      taken[i] = 1;
      continue;
    }
    best = i;
    bestDistance = distance;
  }
  std::deque<Hypothesis> kept;
  std::vector<Hypothesis> dropped;
  for (std::size_t i = 0; i < open.size(); ++i) {
    if (taken[i])
      dropped.push_back(open[i]);
    else if (i != best)
      kept.push_back(open[i]);
  }
  if (best < open.size()) kept.push_back(open[best]);
  open.swap(kept);
  return dropped;
}

// The oracle of OpenList::moveBestNearToTop: of the free entries within `slack` of the nearest
// distance, the least (score, distance, depth from the top) goes to the top; nothing is dropped.
bool referenceBestNearToTop(std::deque<Hypothesis>& open, const Eigen::Vector3d& last, double nearest,
                            double slack, const std::function<bool(const Eigen::Vector3d&)>& occupied,
                            const std::function<double(const Hypothesis&)>& score) {
  std::size_t best = open.size();
  double bestScore = 0, bestDistance = 0;
  for (std::size_t i = open.size(); i-- > 0;) {
    const double distance = (open[i].point - last).norm();
    if (!(distance <= nearest + slack) || occupied(open[i].point)) continue;
    const double v = score(open[i]);
    if (best == open.size() || v < bestScore || (v == bestScore && distance < bestDistance)) {
      best = i;
      bestScore = v;
      bestDistance = distance;
    }
  }
  if (best == open.size()) return false;
  const Hypothesis h = open[best];
  open.erase(open.begin() + static_cast<std::ptrdiff_t>(best));
  open.push_back(h);
  return true;
}

// Random pushes at both ends, pops and shortest steps (the nearest, then the best near it) on points of
// a small lattice (so that distances and scores tie), with a growing set of occupied points: both
// searches of the open list leave exactly the oracle's stack and drop exactly its entries, in its order.
TEST(ShortestOpenList, BothSearchesMatchTheDequeOracleStepForStep) {
  for (const auto mode : {internal::NearestSearch::Indexed, internal::NearestSearch::Linear}) {
    internal::nearestSearchMode() = mode;
    for (std::uint32_t seed = 1; seed <= 20; ++seed) {
      std::mt19937 rng(seed);
      std::uniform_int_distribution<int> coord(-12, 12), op(0, 9);
      std::set<std::tuple<int, int, int>> occupiedCells;
      auto key = [](const Eigen::Vector3d& p) {
        return std::make_tuple(int(std::lround(p.x())), int(std::lround(p.y())), int(std::lround(p.z())));
      };
      const auto occupied = [&](const Eigen::Vector3d& p) { return occupiedCells.count(key(p)) > 0; };
      internal::OpenList list;
      std::deque<Hypothesis> oracle;
      for (int step = 0; step < 3000; ++step) {
        const int o = op(rng);
        const Hypothesis h{Eigen::Vector3d(coord(rng), coord(rng), coord(rng) / 4), Eigen::Vector3d::UnitZ(),
                           step};
        if (o <= 3) {
          list.push_back(h);
          oracle.push_back(h);
        } else if (o == 4) {
          list.push_front(h);
          oracle.push_front(h);
        } else if (o <= 6 && !oracle.empty()) {
          ASSERT_EQ(list.back().parent, oracle.back().parent);
          list.pop_back();
          oracle.pop_back();
        } else if (o == 7) {
          occupiedCells.insert(key(h.point));
        } else if (!oracle.empty()) {
          const Eigen::Vector3d last(coord(rng), coord(rng), 0);
          const std::vector<Hypothesis> a = list.moveNearestFreeToTop(last, 2.0, occupied);
          const std::vector<Hypothesis> b = referenceNearestToTop(oracle, last, occupied);
          ASSERT_EQ(a.size(), b.size()) << "seed " << seed << " step " << step;
          for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i].parent, b[i].parent);
          // Then the choice near the nearest, with a score that ties often (lattice points).
          if (!oracle.empty()) {
            const auto score = [](const Hypothesis& q) {
              return double((std::lround(std::abs(q.point.x())) + std::lround(std::abs(q.point.y()))) % 3);
            };
            const double nearest = (oracle.back().point - last).norm();
            const double slack = 0.5 * (step % 4);
            ASSERT_EQ(list.moveBestNearToTop(last, nearest, slack, occupied, score),
                      referenceBestNearToTop(oracle, last, nearest, slack, occupied, score))
                << "seed " << seed << " step " << step;
          }
        }
        ASSERT_EQ(list.size(), oracle.size());
        if (!oracle.empty()) {
          ASSERT_EQ(list.back().parent, oracle.back().parent) << "seed " << seed;
        }
      }
      // Unwind: the whole stack, top to bottom, is the oracle's.
      while (!oracle.empty()) {
        ASSERT_EQ(list.back().parent, oracle.back().parent);
        list.pop_back();
        oracle.pop_back();
      }
      EXPECT_TRUE(list.empty());
    }
  }
  internal::nearestSearchMode() = internal::NearestSearch::Indexed;
}

// On real pieces the indexed search and the scan over the whole list give the same scan, probe for
// probe (targets, outcomes, points) and the same dropped hypotheses.
TEST(ShortestOpenList, IndexedSearchGivesTheLinearScansScanOnPieces) {
  for (const auto& [piece, online] : std::vector<std::pair<std::string, bool>>{
           {"plate_with_voids", false}, {"plate_with_cutout", true}, {"aerofoil", true}, {"saddle", true}}) {
    internal::nearestSearchMode() = internal::NearestSearch::Linear;
    const SimulatedScan linear = scanPiece(piece, ProbeOrder::Shortest, online);
    internal::nearestSearchMode() = internal::NearestSearch::Indexed;
    const SimulatedScan indexed = scanPiece(piece, ProbeOrder::Shortest, online);
    const ScanResult &a = linear.scan, &b = indexed.scan;
    ASSERT_EQ(a.probeCount(), b.probeCount()) << piece;
    for (std::size_t i = 0; i < a.probeCount(); ++i) {
      ASSERT_EQ(a.probe(i).target, b.probe(i).target) << piece << " probe " << i;
      ASSERT_EQ(a.probe(i).outcome, b.probe(i).outcome) << piece << " probe " << i;
    }
    EXPECT_EQ(a.points, b.points) << piece;
    EXPECT_EQ(a.aliased, b.aliased) << piece;
    EXPECT_EQ(a.hypotheses, b.hypotheses) << piece;
    EXPECT_GT(a.probeCount(), 1000u);
  }
}

}  // namespace
}  // namespace csfa
