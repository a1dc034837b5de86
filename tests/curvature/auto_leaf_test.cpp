// What the curvature feeds: curvature.ply, `csfa curvature`, and the leaf width of `scan --auto-leaf`.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "csfa/curvature/principal_curvatures.h"
#include "csfa/error.h"
#include "csfa/io/curvature_files.h"
#include "csfa/io/scan_files.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/planner/leaf_width.h"
#include "csfa/scan/simulated_scan.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CurvaturePly, RoundTripsPositionsAndDeclaresTheScalars) {
  const TriangleMesh m = meshes::sphere(30);
  const PrincipalCurvatures c = principalCurvatures(m);
  const fs::path dir = testing::freshTempDir("curvature_ply");
  writeCurvaturePly(dir / "a.ply", m, c);
  writeCurvaturePly(dir / "b.ply", m, c);
  EXPECT_EQ(slurp(dir / "a.ply"), slurp(dir / "b.ply"));
  const std::string text = slurp(dir / "a.ply");
  EXPECT_NE(text.find("property float k1\nproperty float k2\n"), std::string::npos);
  EXPECT_NE(text.find("element face " + std::to_string(m.faces.size())), std::string::npos);
  const std::vector<Eigen::Vector3d> back = readPointCloud(dir / "a.ply");
  ASSERT_EQ(back.size(), m.vertices.size());
  for (std::size_t v = 0; v < back.size(); v += 97) EXPECT_LT((back[v] - m.vertices[v]).norm(), 1e-5);
  PrincipalCurvatures wrong = c;
  wrong.k1.pop_back();
  EXPECT_THROW(writeCurvaturePly(dir / "c.ply", m, wrong), InputError);
}

TEST(AutoLeaf, UsesEquationThreeWithTheRobustMaximum) {
  // A small sphere keeps the scan short; R 40 mm, d 3 mm: kappa d = 0.075.
  constexpr double R = 40;
  const TriangleMesh m = meshes::sphere(R);
  SimulatedScanOptions o;
  o.step = 3.0;
  o.autoLeaf = true;
  const SimulatedScan s = simulateScan(m, o);
  const double kappa = summarizeCurvature(principalCurvatures(m)).robustMax;
  ASSERT_TRUE(s.kappa);
  EXPECT_DOUBLE_EQ(*s.kappa, kappa);
  EXPECT_NEAR(kappa, 1 / R, 0.02 / R);
  EXPECT_DOUBLE_EQ(s.leafWidth, leafWidthForCurvature(3.0, kappa));
  EXPECT_EQ(s.leafSource.rfind("auto:", 0), 0u) << s.leafSource;
  // The leaf Eq. (3) gives for the true curvature covers the sphere; so must this one.
  EXPECT_GE(s.coverage.coverage, 0.995);

  o.kappa = 1 / R;
  EXPECT_THROW(simulateScan(m, o), ParameterError);  // --auto-leaf and --kappa exclude each other
  o.kappa.reset();
  o.step = 2.5 * R;  // kappa d > 2: Eq. (3) has no positive leaf
  EXPECT_THROW(simulateScan(m, o), ParameterError);
}

#ifdef CSFA_CLI_PATH
int run(const std::string& args) {
  const int status = std::system((std::string(CSFA_CLI_PATH) + " " + args).c_str());
  return WEXITSTATUS(status);
}

TEST(CurvatureCli, WritesPlyAndSummaryAllOrNothing) {
  const fs::path dir = testing::freshTempDir("curvature_cli");
  ASSERT_EQ(run("curvature --piece saddle --step 3 --quiet --out " + (dir / "out").string() + " >" +
                (dir / "stdout.json").string()),
            0);
  EXPECT_TRUE(fs::exists(dir / "out" / "curvature.ply"));
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "out" / "curvature.json"));
  const double kappa = j["robust_max"]["k_per_mm"];
  EXPECT_NEAR(kappa, 1.0 / 150, 0.05 / 150);  // the saddle's largest |k| (1/R at the centre)
  EXPECT_DOUBLE_EQ(j["eq3"]["leaf_width_mm"].get<double>(), leafWidthForCurvature(3.0, kappa));
  EXPECT_DOUBLE_EQ(j["eq3"]["max_step_mm"].get<double>(), 2 / kappa);
  EXPECT_LT(j["min_k2_per_mm"].get<double>(), 0.0);  // negative Gaussian curvature: both signs
  EXPECT_GT(j["max_k1_per_mm"].get<double>(), 0.0);
  const nlohmann::json brief = nlohmann::json::parse(slurp(dir / "stdout.json"));
  EXPECT_DOUBLE_EQ(brief["robust_max_k_per_mm"].get<double>(), kappa);
  // A bad option fails with exit code 2 and leaves no folder behind.
  EXPECT_EQ(
      run("curvature --piece saddle --radius -1 --quiet --out " + (dir / "bad").string() + " 2>/dev/null"),
      2);
  EXPECT_FALSE(fs::exists(dir / "bad"));
}
#endif

}  // namespace
}  // namespace csfa
