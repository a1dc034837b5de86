#include "csfa/planner/csfa.h"

#include <gtest/gtest.h>

#include <cmath>

#include "csfa/error.h"
#include "csfa/planner/leaf_width.h"
#include "csfa/raycast/embree_scene.h"
#include "csfa/sensor/tri_laser.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

using testing::planeOptions;
using testing::PlaneSensor;

TEST(Csfa, FlatSquareIsAnExactLattice) {
  // On a plane the frame never changes, so CSFA visits the lattice of pitch d once per node: a square
  // of side 2h = 60 mm at d = 3 has 21 x 21 nodes.
  PlaneSensor sensor(30.0);
  const ScanResult r =
      testing::scanOnce(sensor, {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}, planeOptions(3.0, 30.0));
  EXPECT_EQ(r.points.size(), 21u * 21u);
  for (const auto& p : r.points) {
    EXPECT_NEAR(std::remainder(p.x(), 3.0), 0.0, 1e-9);
    EXPECT_NEAR(std::remainder(p.y(), 3.0), 0.0, 1e-9);
  }
  // The ring of nodes just outside the square is probed once each and reads no data.
  EXPECT_EQ(r.boundaryProbes, 4u * 21u);
  EXPECT_EQ(r.probeCount(), r.points.size() + r.boundaryProbes);
  EXPECT_FALSE(r.budgetExhausted);
}

TEST(Csfa, FirstStepsFollowTheStackOrder) {
  // Pushed UP, DOWN, LEFT, RIGHT = -x, +x, -y, +y; the stack pops RIGHT (+y) first.
  PlaneSensor sensor(30.0);
  const ScanResult r =
      testing::scanOnce(sensor, {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}, planeOptions(3.0, 30.0));
  ASSERT_GE(r.probeCount(), 3u);
  EXPECT_NEAR((r.probe(1).target - Eigen::Vector3d(0, 3, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((r.probe(2).target - Eigen::Vector3d(0, 6, 0)).norm(), 0.0, 1e-12);
}

TEST(Csfa, ProbesNeverExceedLeavesAndDroppedHypothesesAreNearKnownPoints) {
  // Sphere of radius 60 scanned at d = 3 with the Eq. (3) leaf, noise on.
  TriangleMesh sphere;
  {
    const int n = 120;
    const double R = 60.0;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j < 2 * n; ++j) {
        const double th = M_PI * i / n, ph = M_PI * j / n;
        sphere.vertices.emplace_back(R * std::sin(th) * std::cos(ph), R * std::sin(th) * std::sin(ph),
                                     R * std::cos(th));
      }
    auto id = [n](int i, int j) { return static_cast<std::uint32_t>(i * 2 * n + (j % (2 * n))); };
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < 2 * n; ++j) {
        if (i > 0) sphere.faces.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        if (i < n - 1) sphere.faces.push_back({id(i, j + 1), id(i + 1, j), id(i + 1, j + 1)});
      }
  }
  const EmbreeScene scene(sphere);
  TriLaser sensor(scene, TriLaserOptions{});
  CsfaOptions o;
  o.step = 3.0;
  o.leafWidth = leafWidthForCurvature(3.0, 1.0 / 60.0);
  o.workspace = boundingBox(sphere).grown(50.0);
  o.recordDropped = true;
  const ScanResult r = testing::scanOnce(sensor, {Eigen::Vector3d(0, 0, 60), Eigen::Vector3d::UnitZ()}, o);

  // Termination by construction: every probe took a leaf that was free.
  EXPECT_LE(r.probeCount(), r.occupiedLeaves);
  EXPECT_GT(r.points.size(), 4.0 * M_PI * 60 * 60 / 9.0);  // at least one point per d^2 of area
  ASSERT_GT(r.aliased, 0u);
  ASSERT_EQ(r.dropped.size(), r.aliased);

  // Every dropped hypothesis is within d of a discovered point or a boundary probe target, up to the
  // sensor noise (3 sigma of the axis point ~ 0.02 mm).
  std::vector<Eigen::Vector3d> known = r.points;
  for (const auto& p : r.probeRecords())
    if (p.outcome == ProbeOutcome::Boundary) known.push_back(p.target);
  double worst = 0.0;
  for (const auto& q : r.dropped) {
    double best = 1e30;
    for (const auto& k : known) best = std::min(best, (k - q).squaredNorm());
    worst = std::max(worst, std::sqrt(best));
  }
  EXPECT_LE(worst, o.step + 0.03);
}

TEST(Csfa, LiteralRuleIsBoundedByItsBudget) {
  PlaneSensor sensor(30.0);
  CsfaOptions o = planeOptions(3.0, 30.0);
  o.rule = AliasRule::Literal;
  o.probeBudget = 300;
  const ScanResult r = testing::scanOnce(sensor, {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}, o);
  EXPECT_EQ(r.probeCount(), 300u);
  EXPECT_TRUE(r.budgetExhausted);
}

TEST(Csfa, LiteralRuleReprobesWhatTheConsumingRuleSkips) {
  // Same plane, no budget pressure: the literal rule re-probes boundary hypotheses (nothing marks them)
  // and hypotheses pushed twice before either was probed, so it needs more probes for the same points.
  PlaneSensor a(30.0), b(30.0);
  CsfaOptions literal = planeOptions(3.0, 30.0);
  literal.rule = AliasRule::Literal;
  literal.probeBudget = 100000;
  const ScanResult l = testing::scanOnce(a, {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}, literal);
  const ScanResult c =
      testing::scanOnce(b, {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}, planeOptions(3.0, 30.0));
  EXPECT_FALSE(l.budgetExhausted);
  EXPECT_GT(l.probeCount(), c.probeCount());
  EXPECT_GE(l.points.size(), c.points.size());
}

TEST(Csfa, RejectsAbsurdOptions) {
  CsfaOptions o = planeOptions(3.0, 30.0);
  o.step = 0.0;
  EXPECT_THROW(CsfaPlanner(o, {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}), ParameterError);
  o = planeOptions(3.0, 30.0);
  o.leafWidth = -1.0;
  EXPECT_THROW(CsfaPlanner(o, {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}), ParameterError);
  o = planeOptions(3.0, 30.0);
  o.workspace = Aabb{};
  EXPECT_THROW(CsfaPlanner(o, {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}), ParameterError);
  o = planeOptions(3.0, 30.0);
  EXPECT_THROW(CsfaPlanner(o, {Eigen::Vector3d(1000, 0, 0), Eigen::Vector3d::UnitZ()}), ParameterError);
}

TEST(Csfa, StartThatSeesNothingIsAnInputError) {
  PlaneSensor sensor(30.0);
  EXPECT_THROW(testing::scanOnce(sensor, {Eigen::Vector3d(0, 0, 20), Eigen::Vector3d::UnitZ()},
                                 planeOptions(3.0, 30.0)),
               InputError);
}

}  // namespace
}  // namespace csfa
