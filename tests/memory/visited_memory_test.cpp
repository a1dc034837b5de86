#include "csfa/memory/visited_memory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "csfa/error.h"
#include "csfa/memory/memory_trace.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"
#include "support/one_step_aside.h"

namespace csfa {
namespace {

MemoryOptions opts(double w, Eigen::Vector3d lo, Eigen::Vector3d hi, MemoryBackend b) {
  return {w, Aabb{lo, hi}, b};
}

// Interleaved occupy()/occupied() calls on points that sit on, or one float/double ulp either side of,
// the planes of several candidate grids (aligned to the workspace minimum, to zero, and to PCL's
// re-centred grid whatever its offset), plus the workspace faces. Every answer must agree.
void compareOnBoundaryPoints(double w, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                             std::uint64_t seed) {
  auto octree = makeVisitedMemory(opts(w, lo, hi, MemoryBackend::Octree));
  auto hash = makeVisitedMemory(opts(w, lo, hi, MemoryBackend::Hash));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 7);
  const Eigen::Vector3d ext = hi - lo;
  auto coordinate = [&](int a) {
    const double x = lo[a] + u(rng) * ext[a];
    double c = x;
    switch (pick(rng)) {
      case 0:
        c = lo[a] + std::round((x - lo[a]) / w) * w;
        break;  // plane of a min-aligned grid
      case 1:
        c = std::round(x / w) * w;
        break;  // plane of a zero-aligned grid
      case 2:
        c = lo[a];
        break;  // workspace faces
      case 3:
        c = hi[a];
        break;
      case 4:
        c = lo[a] + std::round((x - lo[a]) / (w / 2)) * (w / 2);
        break;  // half-leaf offsets
      default:
        break;  // anywhere
    }
    // A float step either way, a double step up or down, or none.
    const int how = pick(rng) % 4;
    return test::oneStepAside(c, how < 2 ? how : how == 2 ? (pick(rng) < 4 ? 2 : 3) : -1);
  };
  for (int i = 0; i < 60000; ++i) {
    const Eigen::Vector3d p(coordinate(0), coordinate(1), coordinate(2));
    if (pick(rng) < 3) {
      ASSERT_EQ(octree->occupy(p), hash->occupy(p)) << "occupy #" << i << " at " << p.transpose();
    } else {
      ASSERT_EQ(octree->occupied(p), hash->occupied(p)) << "occupied #" << i << " at " << p.transpose();
    }
  }
  EXPECT_EQ(octree->occupiedLeaves(), hash->occupiedLeaves());
  EXPECT_GT(hash->occupiedLeaves(), 1000u);
}

TEST(VisitedMemory, HashAgreesWithOctreeNearLeafBoundaries) {
  compareOnBoundaryPoints(1.0, {-20, -30, -5}, {45, 17, 12}, 1);
  compareOnBoundaryPoints(1.73205, {-200.5, -180.25, -60}, {190, 170, 90}, 2);
  compareOnBoundaryPoints(0.1, {0, 0, 0}, {6.4, 6.4, 6.4}, 3);  // 2^6 leaves: no re-centring slack
  compareOnBoundaryPoints(1.0, {0, 0, 0}, {64, 64, 64}, 4);     // exact power of two: the tree grows
  compareOnBoundaryPoints(2.5, {-1000, 3, 7}, {1000, 43, 9}, 5);
}

// The full access pattern of real scans: replay every memory call of a CSFA scan against both backends.
void compareOnScan(const std::string& piece, double step, double kappa) {
  SimulatedScanOptions o;
  o.step = step;
  o.kappa = kappa;
  o.evaluate = false;
  o.memory = MemoryBackend::Octree;
  const TriangleMesh mesh = meshes::makePiece(piece);
  const SimulatedScan s = simulateScan(mesh, o);
  ASSERT_GT(s.scan.points.size(), 1000u);
  const auto calls = memoryTrace(s.scan, step, s.workspace);
  auto octree = makeVisitedMemory({s.leafWidth, s.workspace, MemoryBackend::Octree});
  auto hash = makeVisitedMemory({s.leafWidth, s.workspace, MemoryBackend::Hash});
  const auto a = replay(*octree, calls), b = replay(*hash, calls);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << piece << " call " << i;
  EXPECT_EQ(octree->occupiedLeaves(), hash->occupiedLeaves());

  // The batched look-ups (occupiedMany, prefetching the hash's slots) answer as single calls do.
  auto octree2 = makeVisitedMemory({s.leafWidth, s.workspace, MemoryBackend::Octree});
  auto hash2 = makeVisitedMemory({s.leafWidth, s.workspace, MemoryBackend::Hash});
  const auto c = replayBatched(*octree2, calls), d = replayBatched(*hash2, calls);
  ASSERT_EQ(c.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(c[i], a[i]) << piece << " batched octree call " << i;
    ASSERT_EQ(d[i], a[i]) << piece << " batched hash call " << i;
  }

  // And the scans themselves (the planner's own memory box and call sequence): identical whichever
  // backend the planner used.
  o.memory = MemoryBackend::Hash;
  const SimulatedScan h = simulateScan(mesh, o);
  ASSERT_EQ(h.scan.points.size(), s.scan.points.size());
  EXPECT_TRUE(h.scan.points == s.scan.points);
  EXPECT_EQ(h.scan.probeCount(), s.scan.probeCount());
  EXPECT_EQ(h.scan.aliased, s.scan.aliased);
  EXPECT_EQ(h.scan.occupiedLeaves, s.scan.occupiedLeaves);
}

TEST(VisitedMemory, HashAgreesWithOctreeOnBowlScan) { compareOnScan("bowl", 3.0, 1.0 / 150.0); }
TEST(VisitedMemory, HashAgreesWithOctreeOnSphereScan) { compareOnScan("sphere", 4.0, 1.0 / 150.0); }

TEST(VisitedMemory, OutsideWorkspaceIsOccupiedAndNeverStored) {
  for (auto b : {MemoryBackend::Octree, MemoryBackend::Hash}) {
    auto m = makeVisitedMemory(opts(1.0, {0, 0, 0}, {10, 10, 10}, b));
    EXPECT_TRUE(m->occupied({-0.5, 5, 5}));
    EXPECT_FALSE(m->occupy({11, 5, 5}));
    EXPECT_EQ(m->occupiedLeaves(), 0u);
    EXPECT_FALSE(m->occupied({5, 5, 5}));
    EXPECT_TRUE(m->occupy({5, 5, 5}));
    EXPECT_FALSE(m->occupy({5.1, 5.1, 5.1}));  // same leaf
    EXPECT_TRUE(m->occupied({5.2, 5.0, 5.3}));
    EXPECT_EQ(m->occupiedLeaves(), 1u);
  }
}

// occupiedMany against occupied() one by one, on points inside and outside the workspace and outside
// the (grown) octree box, occupied or not, in batches of every length 1..12.
TEST(VisitedMemory, OccupiedManyAnswersAsSingleLookups) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-12.0, 112.0);
  std::uniform_int_distribution<int> length(1, 12);
  for (auto b : {MemoryBackend::Octree, MemoryBackend::Hash}) {
    auto m = makeVisitedMemory(opts(0.7, {0, 0, 0}, {100, 100, 100}, b));
    for (int i = 0; i < 20000; ++i) m->occupy({u(rng), u(rng), 50.0 + 0.05 * u(rng)});
    int taken = 0, free = 0;
    for (int i = 0; i < 3000; ++i) {
      std::vector<Eigen::Vector3d> points(length(rng));
      for (auto& p : points) p = {u(rng), u(rng), 50.0 + 0.05 * u(rng)};
      bool answers[12];
      m->occupiedMany(points, answers);
      for (std::size_t k = 0; k < points.size(); ++k) {
        ASSERT_EQ(answers[k], m->occupied(points[k])) << i << " point " << k;
        (answers[k] ? taken : free) += 1;
      }
    }
    EXPECT_GT(taken, 3000);
    EXPECT_GT(free, 3000);
  }
}

// A solid block of leaves filled in random order: every position of the hash's 8 x 8 x 8 bricks is set,
// the table is rebuilt many times as it grows, and every leaf of the block and of a shell around it
// answers as the octree does (the bit of each leaf, not only its brick).
TEST(VisitedMemory, HashAgreesWithOctreeOnEveryLeafOfASolidBlock) {
  const double w = 0.5;
  auto octree = makeVisitedMemory(opts(w, {-40, -40, -40}, {40, 40, 40}, MemoryBackend::Octree));
  auto hash = makeVisitedMemory(opts(w, {-40, -40, -40}, {40, 40, 40}, MemoryBackend::Hash));
  std::vector<Eigen::Vector3d> centres;
  for (int i = 0; i < 37; ++i)
    for (int j = 0; j < 29; ++j)
      for (int k = 0; k < 23; ++k)
        if ((i * 7 + j * 3 + k) % 5 != 0) centres.emplace_back(-9.1 + i * w, -7.3 + j * w, -5.2 + k * w);
  std::mt19937_64 rng(7);
  std::shuffle(centres.begin(), centres.end(), rng);
  for (const Eigen::Vector3d& p : centres) ASSERT_EQ(octree->occupy(p), hash->occupy(p));
  std::size_t taken = 0, free = 0;
  for (int i = -3; i < 40; ++i)
    for (int j = -3; j < 32; ++j)
      for (int k = -3; k < 26; ++k) {
        const Eigen::Vector3d p(-9.1 + i * w, -7.3 + j * w, -5.2 + k * w);
        const bool o = octree->occupied(p);
        ASSERT_EQ(o, hash->occupied(p)) << p.transpose();
        (o ? taken : free) += 1;
      }
  EXPECT_EQ(octree->occupiedLeaves(), hash->occupiedLeaves());
  EXPECT_EQ(taken, centres.size());
  EXPECT_GT(free, 10000u);
}

TEST(VisitedMemory, HashStaysUnderSixteenBytesPerLeaf) {
  auto m = makeVisitedMemory(opts(1.0, {0, 0, 0}, {3000, 3000, 10}, MemoryBackend::Hash));
  for (int j = 0; j < 700; ++j)
    for (int i = 0; i < 700; ++i) {
      ASSERT_TRUE(m->occupy({i + 0.5, j + 0.5, 5.0}));
      if ((i + 1) % 97 == 0 && m->occupiedLeaves() > 2000) {
        EXPECT_LE(double(m->bytes()) / double(m->occupiedLeaves()), 16.0 + 1e-9);
      }
    }
  EXPECT_EQ(m->occupiedLeaves(), 490000u);
}

TEST(VisitedMemory, ParsesBackends) {
  EXPECT_EQ(parseMemoryBackend("hash"), MemoryBackend::Hash);
  EXPECT_EQ(parseMemoryBackend("octree"), MemoryBackend::Octree);
  EXPECT_EQ(toString(MemoryBackend::Hash), "hash");
  EXPECT_THROW(parseMemoryBackend("bitmap"), ParameterError);
}

}  // namespace
}  // namespace csfa
