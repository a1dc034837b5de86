// The post-processed raster (planner/raster_path.h, `csfa raster`): a boustrophedon on the flat plate,
// no row segment over a hole, rows along --prefer on a curved part, bad input refused, output replayable.
#include "csfa/planner/raster_path.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "csfa/error.h"
#include "csfa/io/ply_format.h"
#include "csfa/io/scan_files.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/raycast/embree_scene.h"
#include "csfa/scan/simulated_scan.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

// One lifo scan per piece at d = 3 mm (Eq. 3 leaf), shared by the tests.
const ScanResult& scanOf(const std::string& piece) {
  static std::map<std::string, ScanResult> cache;
  auto it = cache.find(piece);
  if (it != cache.end()) return it->second;
  SimulatedScanOptions o;
  o.step = 3.0;
  o.kappa = meshes::pieceInfo(piece).kappaMax;
  o.evaluate = false;
  return cache.emplace(piece, simulateScan(meshes::makePiece(piece), o).scan).first->second;
}

RasterPath rasterOf(const std::string& piece, std::optional<Eigen::Vector3d> prefer = {}) {
  const ScanResult& s = scanOf(piece);
  RasterOptions o;
  o.spacing = 3.0;
  o.prefer = prefer;
  return rasterPath(s.points, s.normals, o);
}

TEST(RasterPath, FlatPlateIsABoustrophedonOfOneStepMoves) {
  const ScanResult& s = scanOf("flat_plate");
  const RasterPath r = rasterOf("flat_plate");
  ASSERT_GT(r.rows, 60u);
  // One segment per row, except in the two rim rows, where the scan itself has gaps (a probe whose
  // beams hang over the rim reads nothing) that the raster does not bridge.
  std::vector<std::size_t> perRow(r.rows, 0);
  for (const RasterSegment& seg : r.segments) ++perRow[seg.row];
  for (std::size_t k = 1; k + 1 < r.rows; ++k) EXPECT_EQ(perRow[k], 1u) << "row " << k;
  // Every move inside a row is one step; a change to the next row is one step, or a diagonal one where
  // the next row starts one waypoint further in.
  for (const RasterSegment& seg : r.segments)
    for (std::size_t i = seg.first + 1; i < seg.first + seg.count; ++i)
      ASSERT_NEAR((r.points[i] - r.points[i - 1]).norm(), 3.0, 0.03) << "move " << i;
  for (std::size_t k = 1; k < r.segments.size(); ++k) {
    const RasterSegment &a = r.segments[k - 1], &b = r.segments[k];
    if (b.row != a.row + 1 || perRow[a.row] != 1 || perRow[b.row] != 1) continue;
    const double change = (r.points[b.first] - r.points[a.first + a.count - 1]).norm();
    EXPECT_GT(change, 2.97) << "row " << b.row;
    EXPECT_LT(change, std::sqrt(2.0) * 3.0 + 0.03) << "row " << b.row;
    // and the rows run in opposite directions (boustrophedon)
    const Eigen::Vector3d da = r.points[a.first + 1] - r.points[a.first];
    const Eigen::Vector3d db = r.points[b.first + 1] - r.points[b.first];
    EXPECT_LT(da.normalized().dot(db.normalized()), -0.999) << "rows " << a.row << ", " << b.row;
  }
  const double ratio = r.length / (double(s.points.size()) * 3.0);
  EXPECT_NEAR(ratio, 1.0, 0.03);
  EXPECT_LT(r.jumpLength, 0.01 * r.length);
  EXPECT_LE(r.maxRowSpacing, 1.5 * 3.0);
}

// Every row segment's waypoints and the points between them lie on the part: a ray from 10 mm above
// along -normal hits the true mesh within 1 mm of it (a segment over a void would hit nothing).
void expectSegmentsOnThePart(const std::string& piece) {
  const RasterPath r = rasterOf(piece);
  const EmbreeScene scene(meshes::makePiece(piece));
  std::size_t checked = 0;
  for (const RasterSegment& seg : r.segments)
    for (std::size_t i = seg.first; i + 1 < seg.first + seg.count; ++i)
      for (const double f : {0.0, 0.25, 0.5, 0.75}) {
        const Eigen::Vector3d q = (1 - f) * r.points[i] + f * r.points[i + 1];
        const Eigen::Vector3d n = (r.normals[i] + r.normals[i + 1]).normalized();
        const std::optional<RayHit> hit = scene.intersect({q + 10.0 * n, -n, 20.0});
        ASSERT_TRUE(hit.has_value()) << piece << ": segment over a hole at " << q.transpose();
        EXPECT_NEAR(hit->distance, 10.0, 1.0) << piece << " at " << q.transpose();
        ++checked;
      }
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(r.segments.size(), r.rows);  // some rows were split at the holes
  EXPECT_LE(r.maxRowSpacing, 1.5 * 3.0);
}

TEST(RasterPath, NoRowSegmentCrossesAVoid) { expectSegmentsOnThePart("plate_with_voids"); }
TEST(RasterPath, NoRowSegmentCrossesTheCutout) { expectSegmentsOnThePart("plate_with_cutout"); }

// On the aerofoil (chord along x, curved; span along y, straight) the moves inside a row are along
// --prefer projected into the tangent plane, either way round.
TEST(RasterPath, RowsFollowThePreferredDirectionOnTheAerofoil) {
  for (const Eigen::Vector3d& prefer : {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 0)}) {
    const RasterPath r = rasterOf("aerofoil", prefer);
    std::size_t moves = 0, along = 0;
    for (const RasterSegment& seg : r.segments)
      for (std::size_t i = seg.first; i + 1 < seg.first + seg.count; ++i) {
        const Eigen::Vector3d& n = r.normals[i];
        const Eigen::Vector3d t = (prefer - prefer.dot(n) * n).normalized();
        const Eigen::Vector3d m = (r.points[i + 1] - r.points[i]).normalized();
        ++moves;
        if (std::abs(m.dot(t)) > 0.99) ++along;
      }
    ASSERT_GT(moves, 1000u);
    EXPECT_EQ(along, moves) << "prefer " << prefer.transpose();
    EXPECT_LE(r.maxRowSpacing, 1.5 * 3.0);
    EXPECT_EQ(r.directionSource, "prefer");
  }
}

// RasterPath::pointsReached, by brute force: the share of the scan's points within d of a waypoint.
double reachedByBruteForce(const ScanResult& s, const RasterPath& r) {
  std::size_t near = 0;
  for (const Eigen::Vector3d& p : s.points) {
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& w : r.points) best = std::min(best, (w - p).squaredNorm());
    if (best <= 9.0) ++near;
  }
  return double(near) / double(s.points.size());
}

// A surface closed round its rows has no one chart: on the sphere and the pipe scanned all round the
// fitted coordinates tore and the raster reached 5 % and 12 % of the points. The cube-face charts reach
// them all, every row segment's moves are steps on the surface, and the plate keeps its one chart.
TEST(RasterPath, ClosedPartsAreRasteredInChartsThatReachEveryPoint) {
  for (const char* piece : {"sphere", "pipe_with_hole"}) {
    const ScanResult& s = scanOf(piece);
    const RasterPath r = rasterOf(piece);
    EXPECT_GT(r.charts, 1u) << piece;
    EXPECT_EQ(r.parts, 1u) << piece;
    EXPECT_NEAR(r.pointsReached, reachedByBruteForce(s, r), 1e-12) << piece;
    EXPECT_GT(r.pointsReached, 0.99) << piece;
    EXPECT_LE(r.maxRowSpacing, 1.5 * 3.0) << piece;
    // About one waypoint per d x d of the part, as on a lattice of pitch d (a pipe's rim rows hold
    // fewer).
    const double lattice = surfaceArea(meshes::makePiece(piece)) / 9.0;
    EXPECT_GT(double(r.points.size()), 0.9 * lattice) << piece;
    EXPECT_LT(double(r.points.size()), 1.15 * lattice) << piece;
  }
  const RasterPath plate = rasterOf("flat_plate");
  EXPECT_EQ(plate.charts, 1u);
  EXPECT_EQ(plate.pointsReached, 1.0);
}

// A row ends at the discovered region's edge, not at the last lattice column short of it: on a dense
// strip 31.5 mm long (x) and 6 mm wide at d = 3, the lattice's columns stop at x = 30, and every row is
// carried on to the strip's end point at 31.5 by a move shorter than d.
TEST(RasterPath, RowsReachTheRegionsEdge) {
  std::vector<Eigen::Vector3d> p, n;
  for (int i = 0; i <= 42; ++i)
    for (int j = 0; j <= 8; ++j) {
      p.emplace_back(0.75 * i, 0.75 * j, 0.0);
      n.emplace_back(Eigen::Vector3d::UnitZ());
    }
  RasterOptions o;
  o.spacing = 3.0;
  o.prefer = Eigen::Vector3d::UnitX();
  const RasterPath r = rasterPath(p, n, o);
  ASSERT_EQ(r.rows, 3u);
  ASSERT_EQ(r.segments.size(), 3u);
  for (const RasterSegment& seg : r.segments) {
    double lo = 1e9, hi = -1e9;
    for (std::size_t i = seg.first; i < seg.first + seg.count; ++i) {
      lo = std::min(lo, r.points[i].x());
      hi = std::max(hi, r.points[i].x());
    }
    EXPECT_NEAR(lo, 0.0, 1e-6) << "row " << seg.row;
    EXPECT_NEAR(hi, 31.5, 1e-6) << "row " << seg.row;
    EXPECT_EQ(seg.count, 12u) << "row " << seg.row;  // 11 columns, then the edge
  }
  EXPECT_LE(r.maxRowSpacing, 3.0 + 1e-6);
  EXPECT_EQ(r.pointsReached, 1.0);
}

// A part of more than fitPoints points is fitted in tiles and stitched. On flat ground (developable)
// the tiles' coordinates are the whole part's: a 230 x 230 grid in tiles of at most 1000 points (64
// tiles) gives the untiled raster's waypoints, to 1e-3 mm. On the curved aerofoil the raster keeps its
// figures.
TEST(RasterPath, TiledFitsGiveTheWholePartsRaster) {
  std::vector<Eigen::Vector3d> p, n;
  for (int i = 0; i < 230; ++i)
    for (int j = 0; j < 230; ++j) {
      p.emplace_back(0.5 * i + 0.01 * std::sin(0.7 * j), 0.5 * j, 0.0);
      n.emplace_back(Eigen::Vector3d::UnitZ());
    }
  RasterOptions o;
  o.spacing = 1.5;
  const RasterPath whole = rasterPath(p, n, o);
  o.fitPoints = 1000;
  const RasterPath tiled = rasterPath(p, n, o);
  ASSERT_EQ(tiled.points.size(), whole.points.size());
  EXPECT_EQ(tiled.segments.size(), whole.segments.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < whole.points.size(); ++i)
    worst = std::max(worst, (tiled.points[i] - whole.points[i]).norm());
  EXPECT_LT(worst, 1e-3);  // the fits' ridge term shrinks the whole part's coordinates by ~1e-4 mm

  const ScanResult& s = scanOf("aerofoil");
  RasterOptions a;
  a.spacing = 3.0;
  const RasterPath one = rasterPath(s.points, s.normals, a);
  a.fitPoints = 1000;
  const RasterPath tiles = rasterPath(s.points, s.normals, a);
  EXPECT_EQ(tiles.pointsReached, one.pointsReached);
  EXPECT_NEAR(double(tiles.points.size()), double(one.points.size()), 0.01 * double(one.points.size()));
  EXPECT_LE(tiles.maxRowSpacing, 1.5 * 3.0);
  EXPECT_LE(tiles.jumps, one.jumps + 5);
}

TEST(RasterPath, DefaultDirectionIsThePrincipalAxisOrTheLongestWorldAxis) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.3 * i, i, 0.01 * (i % 3));
  std::string source;
  const Eigen::Vector3d d = rasterDirection(line, &source);
  EXPECT_EQ(source, "principal axis");
  EXPECT_GT(d.dot(Eigen::Vector3d(0.3, 1, 0).normalized()), 0.999);
  std::vector<Eigen::Vector3d> square;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) square.emplace_back(i, j, 0);
  EXPECT_EQ(rasterDirection(square, &source), Eigen::Vector3d::UnitX());
  EXPECT_EQ(source, "world axis");
}

TEST(RasterPath, RefusesBadInputNamingIt) {
  const std::vector<Eigen::Vector3d> p = {{0, 0, 0}, {3, 0, 0}, {0, 3, 0}};
  const std::vector<Eigen::Vector3d> n(3, Eigen::Vector3d::UnitZ());
  RasterOptions o;
  EXPECT_THROW(rasterPath({}, {}, o), InputError);
  EXPECT_THROW(rasterPath(p, {n[0]}, o), InputError);
  std::vector<Eigen::Vector3d> bad = n;
  bad[1] = Eigen::Vector3d(std::nan(""), 0, 1);
  EXPECT_THROW(rasterPath(p, bad, o), InputError);
  auto option = [&](RasterOptions x) {
    try {
      rasterPath(p, n, x);
    } catch (const ParameterError& e) {
      return e.option();
    }
    return std::string("none");
  };
  RasterOptions x = o;
  x.spacing = 0.0;
  EXPECT_EQ(option(x), "spacing");
  x = o;
  x.spacing = std::nan("");
  EXPECT_EQ(option(x), "spacing");
  x = o;
  x.prefer = Eigen::Vector3d::Zero();
  EXPECT_EQ(option(x), "prefer");
  x.prefer = Eigen::Vector3d(0, 0, 2);  // along the normal everywhere
  EXPECT_EQ(option(x), "prefer");
}

// ---- csfa raster ----

struct CliRun {
  int code = 0;
  std::string err;
};

CliRun runCli(const std::string& args) {
  // One file per test process: ctest runs this suite's tests in parallel processes.
  static const std::string errFile = (testing::freshTempDir("raster_cli") / "err.txt").string();
  const std::string cmd = std::string(CSFA_CLI_PATH) + " raster " + args + " >/dev/null 2>" + errFile;
  const int status = std::system(cmd.c_str());
  std::ifstream in(errFile);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WEXITSTATUS(status), ss.str()};
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The numbers of a CSV file after its header line.
std::vector<double> csvNumbers(const std::string& text) {
  std::vector<double> v;
  std::string body = text.substr(text.find('\n') + 1);
  std::replace(body.begin(), body.end(), ',', ' ');
  std::istringstream in(body);
  for (double x; in >> x;) v.push_back(x);
  return v;
}

// A scan folder as `csfa scan` leaves it, as far as `csfa raster` reads it.
std::filesystem::path scanFolder(const std::string& name, PlyFormat format, bool runJson = true) {
  const std::filesystem::path dir = testing::freshTempDir(name);
  const ScanResult& s = scanOf("plate_with_cutout");
  writePointCloudPly(dir / "points.ply", s.points, s.normals, format);
  if (runJson) writeText(dir / "run.json", "{\"options\": {\"step\": 3}}\n");
  return dir;
}

TEST(RasterCli, WritesTheThreeFilesIdenticallyFromAsciiAndBinaryScans) {
  const auto ascii = scanFolder("raster_ascii", PlyFormat::Ascii);
  const auto binary = scanFolder("raster_binary", PlyFormat::Binary);
  const auto out = testing::freshTempDir("raster_out");
  ASSERT_EQ(runCli("--scan " + ascii.string() + " --out " + (out / "a").string()).code, 0);
  ASSERT_EQ(runCli("--scan " + ascii.string() + " --out " + (out / "b").string()).code, 0);
  ASSERT_EQ(runCli("--scan " + binary.string() + " --out " + (out / "c").string()).code, 0);
  for (const char* f : {"raster.csv", "raster.ply"}) {
    EXPECT_FALSE(slurp(out / "a" / f).empty());
    EXPECT_EQ(slurp(out / "a" / f), slurp(out / "b" / f)) << f;
  }
  // The binary file stores floats, the ASCII one six decimals: the same raster to within that rounding.
  const std::vector<double> a = csvNumbers(slurp(out / "a" / "raster.csv"));
  const std::vector<double> c = csvNumbers(slurp(out / "c" / "raster.csv"));
  ASSERT_EQ(a.size(), c.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], c[i], 1e-3) << "value " << i;
  const std::string csv = slurp(out / "a" / "raster.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "x,y,z,nx,ny,nz");
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "a" / "raster.json"));
  for (const char* key : {"length_mm", "rows", "jumps", "jumps_length_mm", "max_spacing_mm", "coverage"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["spacing_mm"].get<double>(), 3.0);  // from run.json
  EXPECT_TRUE(j["coverage"].is_null());           // no mesh given
}

TEST(RasterCli, BadInputIsOneLineAndExitTwoWithNothingWritten) {
  const auto good = scanFolder("raster_good", PlyFormat::Ascii);
  const auto empty = testing::freshTempDir("raster_empty");
  const auto noStep = scanFolder("raster_nostep", PlyFormat::Ascii, false);
  const auto nan = testing::freshTempDir("raster_nan");
  writeText(
      nan / "points.ply",
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float "
      "z\nproperty float nx\nproperty float ny\nproperty float nz\nend_header\n0 0 0 0 0 1\n3 0 nan 0 0 "
      "1\n");
  const auto out = testing::freshTempDir("raster_bad") / "out";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--scan " + (empty / "missing").string(), "--scan"},
      {"--scan " + empty.string(), "points.ply"},
      {"--scan " + nan.string() + " --spacing 3", "non-finite"},
      {"--scan " + noStep.string(), "--spacing"},
      {"--scan " + good.string() + " --spacing 0", "--spacing"},
      {"--scan " + good.string() + " --spacing abc", "--spacing"},
      {"--scan " + good.string() + " --prefer 0,0,0", "--prefer"},
      {"--scan " + good.string() + " --prefer 0,0,1", "--prefer"},
      {"--scan " + good.string() + " --prefer 1,2", "--prefer"},
  };
  for (const auto& [args, names] : cases) {
    const CliRun r = runCli(args + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}

}  // namespace
}  // namespace csfa
