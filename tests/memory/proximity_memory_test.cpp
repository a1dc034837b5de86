#include <gtest/gtest.h>

#include <random>

#include "csfa/memory/visited_memory.h"

namespace csfa {
namespace {

TEST(ProximityMemory, AgreesWithABruteForceBallTest) {
  MemoryOptions o;
  o.radius = 2.0;  // exclusion radius
  o.workspace = Aabb{Eigen::Vector3d::Constant(-50), Eigen::Vector3d::Constant(50)};
  o.backend = MemoryBackend::Proximity;
  auto memory = makeVisitedMemory(o);
  std::vector<Eigen::Vector3d> stored;
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-40, 40);
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng) * 0.05);  // near a plane: many close calls
    bool near = false;
    for (const auto& q : stored) near = near || (q - p).norm() < 2.0;
    ASSERT_EQ(memory->occupied(p), near) << i;
    if (i % 2 == 0) {
      ASSERT_EQ(memory->occupy(p), !near) << i;
      if (!near) stored.push_back(p);
    }
  }
  EXPECT_EQ(memory->occupiedLeaves(), stored.size());
  EXPECT_TRUE(memory->occupied(Eigen::Vector3d(60, 0, 0)));  // outside the workspace
  EXPECT_FALSE(memory->occupy(Eigen::Vector3d(60, 0, 0)));
}

}  // namespace
}  // namespace csfa
