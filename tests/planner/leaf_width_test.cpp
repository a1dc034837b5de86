#include "csfa/planner/leaf_width.h"

#include <gtest/gtest.h>

#include <cmath>

#include "csfa/error.h"

namespace csfa {
namespace {

TEST(LeafWidth, FlatIsEquationTwo) {
  EXPECT_DOUBLE_EQ(leafWidthFlat(3.0), 3.0 / std::sqrt(3.0));
  EXPECT_DOUBLE_EQ(leafWidthForCurvature(3.0, 0.0), leafWidthFlat(3.0));
}

TEST(LeafWidth, CurvedIsEquationThree) {
  // Bowl of the paper, R = 150 mm, d = 1 mm: w = (1 - 1/300) / sqrt(3).
  EXPECT_NEAR(leafWidthForCurvature(1.0, 1.0 / 150.0), (1.0 - 1.0 / 300.0) / std::sqrt(3.0), 1e-15);
  // A step along the leaf diagonal shrunk by the worst arc-length reduction still spans the leaf.
  for (double kappa : {0.001, 0.01, 0.1}) {
    for (double d : {0.5, 1.0, 3.0, 10.0}) {
      if (kappa * d >= 2.0) continue;
      const double w = leafWidthForCurvature(d, kappa);
      EXPECT_NEAR(std::sqrt(3.0) * w, d - kappa * d * d / 2.0, 1e-12);
      EXPECT_LT(w, leafWidthFlat(d));
    }
  }
}

TEST(LeafWidth, NoSolutionAtOrBeyondTwoOverKappa) {
  EXPECT_DOUBLE_EQ(maxStepForCurvature(0.01), 200.0);
  EXPECT_TRUE(std::isinf(maxStepForCurvature(0.0)));
  EXPECT_THROW(leafWidthForCurvature(200.0, 0.01), ParameterError);
  EXPECT_THROW(leafWidthForCurvature(250.0, 0.01), ParameterError);
  EXPECT_GT(leafWidthForCurvature(199.0, 0.01), 0.0);
  EXPECT_THROW(leafWidthForCurvature(0.0, 0.01), ParameterError);
  EXPECT_THROW(leafWidthForCurvature(1.0, -0.01), ParameterError);
  EXPECT_THROW(leafWidthForCurvature(1.0, std::nan("")), ParameterError);
}

}  // namespace
}  // namespace csfa
