// The csfa binary as a user runs it: files, exit codes, one-line errors, determinism.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "csfa/mesh/load.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun csfa(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd =
      std::string(CSFA_CLI_PATH) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  return {WEXITSTATUS(status), slurp(out), slurp(err)};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A part the toolkit has no generator for: a wavy 240 x 160 mm panel z = 8 sin(x/30) cos(y/45) with
// an elliptical hole and a square one. Max curvature of the graph: about 8/30^2 + ... < 0.012 1/mm.
TriangleMesh wavyPanelWithHoles() {
  TriangleMesh m;
  const int nx = 240, ny = 160;  // 1 mm grid
  auto z = [](double x, double y) { return 8.0 * std::sin(x / 30.0) * std::cos(y / 45.0); };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = i - 120.0, y = j - 80.0;
      m.vertices.emplace_back(x, y, z(x, y));
    }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>(j * (nx + 1) + i); };
  auto inHole = [](double x, double y) {
    const double ex = (x + 50) / 25.0, ey = (y - 10) / 15.0;
    return ex * ex + ey * ey < 1.0 || (std::abs(x - 55) < 12 && std::abs(y + 20) < 12);
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (inHole(i - 119.5, j - 79.5)) continue;
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return validateMesh(std::move(m), "wavy panel").mesh;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::freshTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  fs::path dir_;
};

TEST_F(Cli, UnseenPartWithHolesIsCoveredAndEvalAgrees) {
  const fs::path stl = dir_ / "panel.stl";
  writeStl(wavyPanelWithHoles(), stl);
  const fs::path out = dir_ / "scan";
  const CliRun r = csfa("scan --mesh " + stl.string() + " --step 3 --kappa 0.012 --start 0,0,0 --out " +
                            out.string() + " --quiet",
                        dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // --quiet
  for (const char* f : {"points.ply", "path.csv", "path.ply", "metrics.json", "run.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto metrics = nlohmann::json::parse(slurp(out / "metrics.json"));
  EXPECT_GE(metrics["coverage"].get<double>(), 0.99);

  const CliRun e =
      csfa("eval --mesh " + stl.string() + " --points " + (out / "points.ply").string() + " --step 3", dir_);
  ASSERT_EQ(e.code, 0) << e.err;
  const auto eval = nlohmann::json::parse(e.out);
  // Same mesh, same ground-truth seed and count: the same figures from the written cloud (PLY keeps
  // 6 decimals, far below the 3 mm radius).
  EXPECT_NEAR(eval["coverage"].get<double>(), metrics["coverage"].get<double>(), 1e-4);
  EXPECT_EQ(eval["points"], metrics["points"]);
  const auto run = nlohmann::json::parse(slurp(out / "run.json"));
  EXPECT_EQ(run["options"]["seed"], 1);
  EXPECT_EQ(run["options"]["step"], 3.0);  // every option, by its flag name
  EXPECT_TRUE(run["versions"].contains("CGAL"));
}

TEST_F(Cli, SameSeedGivesIdenticalFiles) {
  const std::string args = "scan --piece plate_with_voids --step 4 --kappa 0 --seed 3 --quiet --out ";
  ASSERT_EQ(csfa(args + (dir_ / "a").string(), dir_).code, 0);
  ASSERT_EQ(csfa(args + (dir_ / "b").string(), dir_).code, 0);
  for (const char* f : {"points.ply", "path.csv", "path.ply", "metrics.json"})
    EXPECT_EQ(slurp(dir_ / "a" / f), slurp(dir_ / "b" / f)) << f;
  ASSERT_EQ(
      csfa("scan --piece plate_with_voids --step 4 --kappa 0 --seed 4 --quiet --out " + (dir_ / "c").string(),
           dir_)
          .code,
      0);
  EXPECT_NE(slurp(dir_ / "a" / "points.ply"), slurp(dir_ / "c" / "points.ply"));
}

TEST_F(Cli, SplinePlannerReplaysByteForByte) {
  // The spline baseline goes through the same drive loop: its run recorded and replayed is the same scan.
  const std::string planner = " --planner spline --spline-form parametric --step 10 --quiet --out ";
  ASSERT_EQ(csfa("scan --piece aerofoil --record" + planner + (dir_ / "rec").string(), dir_).code, 0);
  const std::string replay =
      "replay --readings " + (dir_ / "rec" / "readings.csv").string() + " --piece aerofoil";
  ASSERT_EQ(csfa(replay + planner + (dir_ / "rep").string(), dir_).code, 0);
  for (const char* f : {"points.ply", "path.csv"})
    EXPECT_EQ(slurp(dir_ / "rec" / f), slurp(dir_ / "rep" / f)) << f;
  const nlohmann::json run = nlohmann::json::parse(slurp(dir_ / "rec" / "run.json"));
  EXPECT_EQ(run["options"]["planner"], "spline");
  EXPECT_EQ(run["options"]["spline_form"], "parametric");
}

// Each bad input: exit 2, one line on stderr naming the problem, no output folder.
struct BadCase {
  std::string name, args, expect;
};

TEST_F(Cli, BadInputIsOneLineAndExitTwo) {
  const fs::path nonManifold = dir_ / "fin.obj";
  std::ofstream(nonManifold) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
  const fs::path nanMesh = dir_ / "nan.obj";
  std::ofstream(nanMesh) << "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n";
  const fs::path garbage = dir_ / "garbage.stl";
  std::ofstream(garbage) << "this is not an stl file at all";
  std::ofstream(dir_ / "part.xyz") << "0 0 0\n";
  const fs::path plate = dir_ / "plate.stl";
  writeStl(testing::gridPlane(50, 10), plate);
  const fs::path metres = dir_ / "plate_in_metres.stl";  // 0.1 m across: 0.14 mm in the file's numbers
  writeStl(testing::gridPlane(0.05, 10), metres);
  const std::vector<BadCase> cases = {
      {"missing file", "scan --mesh /nonexistent/part.stl --kappa 0", "no such file"},
      {"part in metres", "scan --mesh " + metres.string() + " --kappa 0",
       "less than one step (3 mm): is it in another unit? --scale"},
      {"unknown format", "scan --mesh " + (dir_ / "part.xyz").string() + " --kappa 0", "unknown mesh format"},
      {"parse failure", "scan --mesh " + garbage.string() + " --kappa 0", garbage.string()},
      {"non-manifold", "scan --mesh " + nonManifold.string() + " --kappa 0", "non-manifold"},
      {"nan coordinates", "scan --mesh " + nanMesh.string() + " --kappa 0", "non-finite"},
      {"nan start", "scan --mesh " + plate.string() + " --kappa 0 --start nan,0,0", "--start"},
      {"zero step", "scan --mesh " + plate.string() + " --kappa 0 --step 0", "--step"},
      {"step too large for kappa", "scan --mesh " + plate.string() + " --kappa 1 --step 3", "--kappa"},
      {"negative leaf", "scan --mesh " + plate.string() + " --leaf -1", "--leaf"},
      {"no curvature", "scan --mesh " + plate.string(), "--kappa"},
      {"start off the part", "scan --mesh " + plate.string() + " --kappa 0 --start 0,0,500", "--start"},
      {"start sees nothing",
       "scan --mesh " + plate.string() + " --kappa 0 --start 0,0,0 --start-normal 1,0,0", "sees no surface"},
      {"bad scale", "scan --mesh " + plate.string() + " --kappa 0 --scale -2", "--scale"},
      {"unknown piece", "scan --piece teapot --kappa 0", "teapot"},
      {"four numbers for --start", "scan --mesh " + plate.string() + " --kappa 0 --start 1,2,3,4", "--start"},
      {"trailing comma", "scan --mesh " + plate.string() + " --kappa 0 --start 1,2,3,", "--start"},
      {"negative seed", "scan --mesh " + plate.string() + " --kappa 0 --seed -1", "--seed"},
      {"seven numbers for --reach", "scan --mesh " + plate.string() + " --kappa 0 --reach 0,0,0,1,1,1,1",
       "--reach"},
      {"empty --reach box", "scan --mesh " + plate.string() + " --kappa 0 --reach 0,0,0,-1,1,1", "--reach"},
      {"leaf below the noise", "scan --mesh " + plate.string() + " --kappa 0 --leaf 0.001", "--leaf"},
      {"step far too small", "scan --piece bowl --kappa 0 --step 0.02", "--step"},
      {"--memory with --online", "scan --mesh " + plate.string() + " --online --memory octree", "--memory"},
      {"empty --domain", "scan --mesh " + plate.string() + " --planner spline --domain -5,-5,-5,5",
       "--domain"},
      {"inverted --domain", "scan --mesh " + plate.string() + " --planner spline --domain 5,-5,-5,5",
       "--domain"},
      {"--domain beyond the reach",
       "scan --mesh " + plate.string() + " --planner spline --domain -500,-5,5,5", "--domain"},
      {"step larger than --domain", "scan --mesh " + plate.string() + " --planner spline --domain -1,-5,1,5",
       "--step"},
      {"three numbers for --domain", "scan --mesh " + plate.string() + " --planner spline --domain 1,2,3",
       "--domain"},
      {"--domain without spline", "scan --mesh " + plate.string() + " --kappa 0 --domain -5,-5,5,5",
       "--domain"},
      {"unknown --planner", "scan --mesh " + plate.string() + " --planner bspline", "--planner"},
      {"absurd beam radius", "scan --mesh " + plate.string() + " --kappa 0 --beam-radius 0", "--beam-radius"},
  };
  for (const auto& c : cases) {
    const fs::path out = dir_ / "out";
    const CliRun r = csfa(c.args + " --quiet --out " + out.string(), dir_);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.name;
    EXPECT_TRUE(r.out.empty()) << c.name;
  }
}

// ----- bad input: paths, subcommands, what scan refuses -----

TEST_F(Cli, NonUtf8PathIsRefusedBeforeAnyWork) {
  // Regression: "internal error" (exit 1) from the JSON writer, after the whole scan had run.
  const fs::path plate = dir_ / "plate.stl";
  writeStl(testing::gridPlane(50, 10), plate);
  const std::string bad = "caf\xe9";  // Latin-1, not UTF-8
  const fs::path badMesh = dir_ / (bad + ".stl");
  writeStl(testing::gridPlane(50, 10), badMesh);
  const std::vector<BadCase> cases = {
      {"--mesh", "scan --mesh " + badMesh.string() + " --kappa 0 --out " + (dir_ / "out").string(),
       "--mesh: not valid UTF-8 (byte 0xE9"},
      {"--out", "scan --mesh " + plate.string() + " --kappa 0 --out " + (dir_ / bad).string(),
       "--out: not valid UTF-8"},
      {"--out=", "curvature --piece saddle --out=" + (dir_ / bad).string(), "--out: not valid UTF-8"},
  };
  for (const auto& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    const CliRun r = csfa(c.args + " --quiet", dir_);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0) << c.name;
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / bad)) << c.name;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << c.name;
  }
}

TEST_F(Cli, UnknownSubcommandIsNamed) {
  // Regression: "A subcommand is required".
  const CliRun r = csfa("scna --piece bowl", dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("csfa: error: unknown subcommand 'scna' (expected one of ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("scan"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(Cli, VersionNamesTheToolkitAndTheLibrariesRunJsonRecords) {
  // `csfa --version`: one line on stdout, exit 0, the same versions a scan writes into run.json.
  const CliRun v = csfa("--version", dir_);
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_TRUE(v.err.empty()) << v.err;
  EXPECT_EQ(std::count(v.out.begin(), v.out.end(), '\n'), 1) << v.out;
  ASSERT_EQ(
      csfa("scan --piece flat_plate --step 20 --kappa 0 --quiet --out " + (dir_ / "v").string(), dir_).code,
      0);
  const auto versions = nlohmann::json::parse(slurp(dir_ / "v" / "run.json")).at("versions");
  std::string expected = "csfa " + versions.at("csfa").get<std::string>() + " (";
  for (const char* lib : {"CGAL", "PCL", "Embree", "assimp", "Eigen", "compiler"})
    expected +=
        std::string(lib == std::string("CGAL") ? "" : ", ") + lib + " " + versions.at(lib).get<std::string>();
  EXPECT_EQ(v.out, expected + ")\n");
  // Only the top level takes it.
  EXPECT_EQ(csfa("scan --version", dir_).code, 2);
}

TEST_F(Cli, PiecesRefuseAStepTooLargeForAPieceBeforePrintingAnyRow) {
  // Regression: `csfa pieces --step 150` printed the header and four rows, then failed at the pipe with
  // an error naming --kappa, which the command does not take.
  for (const char* step : {"150", "119", "-3"}) {
    const CliRun r = csfa(std::string("pieces --quiet --step ") + step, dir_);
    EXPECT_EQ(r.code, 2) << step;
    EXPECT_TRUE(r.out.empty()) << step << ": " << r.out;
    EXPECT_EQ(r.err.rfind("csfa: error: --step: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_NE(csfa("pieces --quiet --step 150", dir_).err.find("pipe_with_hole"), std::string::npos);
}

TEST_F(Cli, EvalAndCurvatureRefuseWhatScanRefuses) {
  // Regression: eval took --gt-seed -1, --step 1e9, --rim-band 1e9 (coverage 0, gap 0) and --samples 1
  // (coverage 1); curvature --step 400 exited 0 with a null leaf.
  const fs::path plate = dir_ / "plate.stl";
  writeStl(testing::gridPlane(50, 10), plate);
  const fs::path cloud = dir_ / "cloud.ply";
  std::ofstream(cloud) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n0 0 0\n";
  const std::string eval = "eval --mesh " + plate.string() + " --points " + cloud.string() + " --step 3";
  const fs::path cap =
      dir_ / "cap.stl";  // z = (x^2 + y^2) / 100: kappa about 0.02 / mm, 2 / kappa about 100 mm
  writeStl(
      testing::heightField(20, 20, 2.0, {-20, -20}, [](double x, double y) { return (x * x + y * y) / 100; }),
      cap);
  const fs::path metres = dir_ / "plate_in_metres.stl";
  writeStl(testing::gridPlane(0.05, 10), metres);
  const std::vector<BadCase> cases = {
      {"negative gt seed", eval + " --gt-seed -1", "--gt-seed"},
      {"part in metres", "eval --mesh " + metres.string() + " --points " + cloud.string() + " --step 3",
       "less than one step"},
      {"huge step", "eval --mesh " + plate.string() + " --points " + cloud.string() + " --step 1e9",
       "--step"},
      {"huge rim band", eval + " --rim-band 1e9", "--rim-band"},
      {"one sample", eval + " --samples 1", "--samples"},
      {"curvature step beyond 2/kappa",
       "curvature --mesh " + cap.string() + " --step 400 --quiet --out " + (dir_ / "out").string(),
       "--step 400 mm is too large"},
  };
  for (const auto& c : cases) {
    const CliRun r = csfa(c.args, dir_);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.name << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << c.name;
  }
  EXPECT_EQ(csfa(eval + " --samples 1000", dir_).code, 0);  // the least sample count allowed
}

// Regression: a flat plate exported as two triangles (a CAD export's flat face is its corners alone)
// could not be scanned without --start and --kappa: every vertex lies on its rim ("no vertex lies 10 mm
// away from the mesh's rims"), and the curvature fit found too few vertices ("a tiny component").
TEST_F(Cli, APlateOfTwoTrianglesScansWithTheDefaultStartAndAutoLeaf) {
  TriangleMesh quad;
  quad.vertices = {{0, 0, 0}, {100, 0, 0}, {100, 100, 0}, {0, 100, 0}};
  quad.faces = {{0, 1, 2}, {0, 2, 3}};
  const fs::path stl = dir_ / "cad_plate.stl";
  writeStl(quad, stl);
  const CliRun r =
      csfa("scan --mesh " + stl.string() + " --auto-leaf --quiet --out " + (dir_ / "out").string(), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json m = nlohmann::json::parse(r.out);
  EXPECT_NEAR(m["leaf_width_mm"].get<double>(), 3.0 / std::sqrt(3.0), 1e-12);  // Eq. (3) with kappa 0
  EXPECT_GT(m["coverage"].get<double>(), 0.999);
}

TEST_F(Cli, APartWhollyInTheRimBandReportsNullCoverageNotZero) {
  // Regression: a strip narrower than twice the rim band had every sample excluded, and eval and scan
  // reported coverage 0 with a largest gap of 0 mm.
  const fs::path strip = dir_ / "strip.stl";  // 100 x 8 mm: every point within 4 mm of a long edge
  writeStl(testing::heightField(50, 4, 2.0, {0, 0}, [](double, double) { return 0.0; }), strip);
  const fs::path cloud = dir_ / "cloud.ply";
  std::ofstream(cloud) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n50 4 0\n";
  const std::string eval = "eval --mesh " + strip.string() + " --points " + cloud.string() + " --step 3";
  const CliRun r = csfa(eval, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("lies within the rim band (5 mm"), std::string::npos) << r.err;
  const nlohmann::json m = nlohmann::json::parse(r.out);
  EXPECT_EQ(m["rim_samples_excluded"], m["ground_truth_samples"]);
  EXPECT_TRUE(m["coverage"].is_null());
  EXPECT_TRUE(m["coverage_raster"].is_null());
  EXPECT_TRUE(m["largest_gap_mm"].is_null());
  // The raw figures count every sample: the one point lies within 3 mm of a few of them only.
  EXPECT_GT(m["coverage_raw"].get<double>(), 0.0);
  EXPECT_LT(m["coverage_raw"].get<double>(), 0.2);
  // A narrower band leaves samples to count, and the figures are numbers again.
  const CliRun narrow = csfa(eval + " --rim-band 2", dir_);
  ASSERT_EQ(narrow.code, 0) << narrow.err;
  EXPECT_TRUE(narrow.err.empty()) << narrow.err;
  const nlohmann::json n = nlohmann::json::parse(narrow.out);
  EXPECT_TRUE(n["coverage"].is_number());
  EXPECT_GT(n["largest_gap_mm"].get<double>(), 40.0);  // the strip's far ends
}

}  // namespace
// Library errors name the options-struct field; the CLI shows the flag the user gave, and numbers read
// as numbers (regressions: "--leaf ... is absurd" without --leaf, "--kappa" for --auto-leaf,
// "-9223372036854775808 probes", "2/kappa = 0.000000 mm", a seed of 2^64 clamped).
TEST_F(Cli, MessagesNameTheOptionTheUserGave) {
  struct Case {
    std::string args, expect, never;
  };
  const fs::path readings = dir_ / "readings.csv";
  std::ofstream(readings)
      << "index,origin_x,origin_y,origin_z,direction_x,direction_y,direction_z,result,point_x,"
         "point_y,point_z,normal_x,normal_y,normal_z\n0,0,0,30,0,0,-1,no_data,,,,,,\n";
  const std::vector<Case> cases = {
      {"scan --piece flat_plate --kappa 0.666 --step 3",
       "--kappa: Eq. (3) gives a leaf width of 0.00173205 mm", "--leaf"},
      {"scan --piece bowl --auto-leaf --step 400", "--auto-leaf:", "--kappa"},
      {"scan --piece flat_plate --kappa 0 --step 1e-320", "--step:", "-9223372036854775808"},
      {"scan --piece flat_plate --kappa 1e9 --step 3", "2/kappa = 2e-09 mm", "0.000000"},
      {"scan --piece flat_plate --kappa 0 --seed 18446744073709551616", "--seed: '18446744073709551616'",
       "clamp"},
      {"scan --piece flat_plate --memory proximity --online", "--memory:", "--leaf"},
      {"replay --readings " + readings.string() + " --kappa 0", "--reach: is required without a mesh",
       "internal"},
      {"replay --readings " + (dir_ / "none.csv").string() + " --kappa 0", "cannot open the readings file",
       "internal"},
      {"serve --kappa 0 --reach -1,-1,-1,1,1,1", "--start: is required", "internal"},
      {"serve --kappa 0 --reach -1,-1,-1,1,1,1 --start 0,0,0 --start-normal 0,0,1 --listen nowhere",
       "--listen: 'nowhere' is not HOST:PORT", "internal"},
  };
  for (const auto& c : cases) {
    const fs::path out = dir_ / "out";
    const CliRun r = csfa(c.args + " --quiet --out " + out.string(), dir_);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.find(c.never), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

// The operator may hold the sensor at its stand-off instead of touching the part (regression: "--start
// 30 mm from the surface: put it on the part"); an unreachable robot start says so on stderr.
TEST_F(Cli, StartAtTheSensorsStandOffAndUnreachableRobotStart) {
  const fs::path out = dir_ / "standoff";
  const CliRun r =
      csfa("scan --piece flat_plate --step 6 --kappa 0 --start 10,10,30 --quiet --out " + out.string(), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto run = nlohmann::json::parse(slurp(out / "run.json"));
  EXPECT_NEAR(run["configuration"]["start_point"][2].get<double>(), 0.0, 1e-9);  // the surface point below
  const CliRun far =
      csfa("scan --piece flat_plate --step 6 --kappa 0 --start 10,10,60 --quiet --out " + out.string(), dir_);
  EXPECT_EQ(far.code, 2);
  EXPECT_NE(far.err.find("--start: 60 mm from the surface"), std::string::npos) << far.err;
  const CliRun robot =
      csfa("scan --piece flat_plate --step 6 --kappa 0 --robot ur10e --base 0,-3000,-300 --quiet --out " +
               (dir_ / "far").string(),
           dir_);
  EXPECT_EQ(robot.code, 0) << robot.err;
  EXPECT_NE(robot.err.find("out of the robot's reach"), std::string::npos) << robot.err;
}

}  // namespace csfa
