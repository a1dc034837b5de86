#include "csfa/scan/sweep.h"

#include <gtest/gtest.h>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"

namespace csfa {
namespace {

TEST(Sweep, ParallelRunsEqualSerialRuns) {
  const std::vector<TriangleMesh> meshes = {meshes::flatPlate(120, 100, 5), meshes::saddle(),
                                            meshes::bowl(80)};
  std::vector<SweepCase> cases;
  for (const TriangleMesh& m : meshes)
    for (double step : {3.0, 5.0})
      for (double leafScale : {1.0, 0.7}) {
        SweepCase c{&m, {}};
        c.options.step = step;
        c.options.leafWidth = leafScale * step / std::sqrt(3.0);
        c.options.coverage.samples = 20000;
        c.options.sensor.beams.seed = static_cast<std::uint64_t>(cases.size() + 1);
        cases.push_back(c);
      }
  const auto serial = sweep(cases, {false});
  const auto parallel = sweep(cases, {true});
  ASSERT_EQ(serial.size(), cases.size());
  ASSERT_EQ(parallel.size(), cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_GT(serial[i].scan.points.size(), 100u);
    EXPECT_TRUE(serial[i].scan.points == parallel[i].scan.points);
    EXPECT_TRUE(serial[i].scan.normals == parallel[i].scan.normals);
    EXPECT_EQ(serial[i].scan.probeCount(), parallel[i].scan.probeCount());
    EXPECT_EQ(serial[i].scan.aliased, parallel[i].scan.aliased);
    EXPECT_EQ(serial[i].coverage.coverage, parallel[i].coverage.coverage);
    EXPECT_EQ(serial[i].coverage.largestGap, parallel[i].coverage.largestGap);
    EXPECT_EQ(serial[i].leafWidth, cases[i].options.leafWidth.value());
  }
  // Different cases really are different runs (the comparison above is not vacuous).
  EXPECT_NE(serial[0].scan.points.size(), serial[2].scan.points.size());
}

TEST(Sweep, CaseWithoutMeshIsAParameterError) { EXPECT_THROW(sweep({SweepCase{}}), ParameterError); }

}  // namespace
}  // namespace csfa
