// The UR10e collision model: FCL's capsule clearance against a brute-force point-to-segment distance,
// the clearance of the zero pose to a plane computed by hand from the DH table, a move through a panel
// reported as a contact and a move beside it not, and conservative advancement never missing a contact
// that dense uniform sampling finds.
#include "csfa/robot/collision_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"

namespace csfa {
namespace {

// A horizontal square panel centred at `centre` (side `side`, grid spacing `h`), as a triangle mesh.
TriangleMesh panel(const Eigen::Vector3d& centre, double side, double h) {
  TriangleMesh m;
  const int n = static_cast<int>(std::ceil(side / h));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      m.vertices.push_back(centre +
                           Eigen::Vector3d(-0.5 * side + i * side / n, -0.5 * side + j * side / n, 0));
  const auto id = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

TEST(ArmCollision, CapsuleClearanceMatchesBruteForcePointToSegment) {
  const ArmGeometry g;
  const double h = 2.0;  // panel grid spacing: the mesh's true distance is within h of its vertices'
  const TriangleMesh mesh = panel(Eigen::Vector3d(0, 0, 0), 200.0, h);
  const ArmObstacle obstacle = ArmObstacle::fromMesh(mesh);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    // Nine capsules (no flat head) scattered above the panel; the brute force is over its vertices.
    std::array<Capsule, kArmBodies> bodies;
    double brute = std::numeric_limits<double>::infinity();
    for (Capsule& c : bodies) {
      c.a = Eigen::Vector3d(150 * u(rng), 150 * u(rng), 120 + 40 * u(rng));
      c.b = c.a + Eigen::Vector3d(100 * u(rng), 100 * u(rng), 30 * u(rng));
      c.radius = 20 + 10 * u(rng);
      for (const Eigen::Vector3d& v : mesh.vertices)
        brute = std::min(brute, pointSegmentDistance(v, c.a, c.b) - c.radius);
    }
    ASSERT_GT(brute, 1.0);
    const double fcl = obstacle.clearance(bodies, g);
    EXPECT_LE(fcl, 1.1 * brute + 1e-3) << trial;  // FCL prunes its BVH within 10 %
    EXPECT_GE(fcl, brute - h) << trial;
  }
}

TEST(ArmCollision, OneBodysClearanceIsItsShareOfTheArms) {
  // The head alone at a tool pose (what a pose search checks before any configuration is solved): the
  // arm's clearance is the least of its bodies' own, and the flat head over a panel is by hand its
  // height less nothing (axis vertical: the flat end is the lowest point).
  const ArmGeometry g;
  const TriangleMesh mesh = panel(Eigen::Vector3d(0, 0, 0), 400.0, 10.0);
  const ArmObstacle obstacle = ArmObstacle::fromMesh(mesh);
  const Capsule head{Eigen::Vector3d(0, 0, 130), Eigen::Vector3d(0, 0, 30), g.headRadius, true};
  const double c = obstacle.clearance(head, g);
  EXPECT_GE(c, 30.0 - 1e-6);
  EXPECT_LE(c, 1.1 * 30.0);
  const Capsule tilted{Eigen::Vector3d(60, 0, 110), Eigen::Vector3d(0, 0, 30), g.headRadius, true};
  EXPECT_LT(obstacle.clearance(tilted, g), 30.0 - 5.0);  // the rim of a tilted flat end dips lower
  Ur10eOptions placed;
  placed.base = Eigen::Isometry3d(Eigen::Translation3d(-700, 0, -300));
  const Ur10e arm(placed);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    JointVector q;
    for (int j = 0; j < 6; ++j) q[j] = 1.5 * u(rng);
    const std::array<Capsule, kArmBodies> bodies = armBodies(arm, q, g);
    double least = std::numeric_limits<double>::infinity();
    for (const Capsule& b : bodies) least = std::min(least, obstacle.clearance(b, g));
    EXPECT_NEAR(obstacle.clearance(bodies, g), least, 0.1 * least + 1e-9) << trial;
  }
}

TEST(ArmCollision, PointSegmentDistance) {
  const Eigen::Vector3d a(0, 0, 0), b(10, 0, 0);
  EXPECT_DOUBLE_EQ(pointSegmentDistance(Eigen::Vector3d(5, 3, 4), a, b), 5.0);
  EXPECT_DOUBLE_EQ(pointSegmentDistance(Eigen::Vector3d(-3, 4, 0), a, b), 5.0);
  EXPECT_DOUBLE_EQ(pointSegmentDistance(Eigen::Vector3d(13, 0, 4), a, b), 5.0);
  EXPECT_DOUBLE_EQ(pointSegmentDistance(Eigen::Vector3d(1, 2, 0), a, a), std::sqrt(5.0));
}

// Zero pose, from the DH table: the arm lies along -x at height d1, wrist 2 hangs down by d5 (its
// capsule bottom at d1 - d5 - wristRadius = 0.85 mm), the flange and the head point along -y at height
// d1 - d5 (head rim bottom at 60.85 - 30 mm). Nothing else is lower over the panel x in [-1400, -300]
// (the base column, bottom at z = 0, stands outside it).
constexpr double kD1 = 180.7, kD5 = 119.85;

TEST(ArmCollision, ZeroPoseClearanceToAPlaneByHand) {
  const Ur10e arm;
  const ArmGeometry g;
  const double z = -100.0;
  const TriangleMesh floorPanel = panel(Eigen::Vector3d(-850, -150, z), 1100.0, 100.0);
  const ArmObstacle obstacle = ArmObstacle::fromMesh(floorPanel);
  const double expected = kD1 - kD5 - g.wristRadius - z;
  const double c = obstacle.clearance(arm, JointVector::Zero(), g);
  EXPECT_GE(c, expected - 1e-6);
  EXPECT_LE(c, 1.1 * expected);  // FCL's 10 % pruning bound
  // The analytic floor plane agrees (the panel pushed far away).
  ArmGeometry withFloor = g;
  withFloor.floor = z;
  const ArmObstacle far = ArmObstacle::fromMesh(panel(Eigen::Vector3d(0, 0, 5000), 10.0, 10.0));
  EXPECT_NEAR(far.clearance(arm, JointVector::Zero(), withFloor), expected, 1e-9);
}

TEST(ArmCollision, MoveThroughAPanelIsAContactAndOneBesideItIsNot) {
  const Ur10e arm;
  const ArmGeometry g;
  // A small panel at the height of the upper arm, below the arm's path only around q1 = 0.
  const ArmObstacle obstacle = ArmObstacle::fromMesh(panel(Eigen::Vector3d(-800, 0, kD1), 120.0, 10.0));
  JointVector from = JointVector::Zero(), to = JointVector::Zero();
  from[0] = -0.8;
  to[0] = 0.8;
  // Both ends are clear of it: only sampling the move finds the contact.
  EXPECT_GT(obstacle.clearance(arm, from, g), 50.0);
  EXPECT_GT(obstacle.clearance(arm, to, g), 50.0);
  const MoveClearance through = obstacle.checkMove(arm, from, to, g);
  EXPECT_TRUE(through.contact);
  EXPECT_LT(through.minClearance, g.contactTolerance);
  EXPECT_GE(through.samples, 2u);

  // Beside it: the same sweep with the arm raised by q2 (the arm turns away from the panel). The
  // clearance along it is never less than at its ends' nearest approach.
  JointVector upFrom = from, upTo = to;
  upFrom[1] = upTo[1] = -0.6;
  const MoveClearance beside = obstacle.checkMove(arm, upFrom, upTo, g);
  EXPECT_FALSE(beside.contact);
  EXPECT_GT(beside.minClearance, g.contactTolerance);
  // The hand-computed case: the zero pose over a plane 100 mm below, moved straight up by q2: the
  // clearance is least at the start, d1 - d5 - r_wrist + 100.
  const ArmObstacle plane = ArmObstacle::fromMesh(panel(Eigen::Vector3d(-850, -150, -100), 1100.0, 100.0));
  JointVector raised = JointVector::Zero();
  raised[1] = -0.4;
  const MoveClearance lift = plane.checkMove(arm, JointVector::Zero(), raised, g);
  EXPECT_FALSE(lift.contact);
  EXPECT_GE(lift.minClearance, kD1 - kD5 - g.wristRadius + 100.0 - 1e-6);
  EXPECT_LE(lift.minClearance, 1.1 * (kD1 - kD5 - g.wristRadius + 100.0));
}

TEST(ArmCollision, AdvancementNeverMissesAContactThatDenseSamplingFinds) {
  const Ur10e arm;
  const ArmGeometry g;
  const ArmObstacle obstacle = ArmObstacle::fromMesh(panel(Eigen::Vector3d(-800, 0, kD1), 120.0, 10.0));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int contacts = 0;
  for (int trial = 0; trial < 16; ++trial) {
    JointVector from, to;
    for (int j = 0; j < 6; ++j) {
      from[j] = 0.5 * u(rng);
      to[j] = 0.5 * u(rng);
    }
    from[0] = -0.9;
    to[0] = 0.9;
    bool dense = false;
    for (int k = 0; k <= 200 && !dense; ++k)
      dense = obstacle.clearance(arm, from + (k / 200.0) * (to - from), g) <= 0.0;
    const MoveClearance m = obstacle.checkMove(arm, from, to, g);
    if (dense) {
      ++contacts;
      EXPECT_TRUE(m.contact) << trial;
    }
  }
  EXPECT_GT(contacts, 2);  // the trials do cross the panel
}

TEST(ArmCollision, SweepRadiiBoundTheMotionOfEveryBody) {
  // Finite-difference check of the bound: |dp| <= sum_j |dq_j| R_j for every body end point.
  const Ur10e arm;
  const ArmGeometry g;
  const JointVector r = sweepRadii(arm, g);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    JointVector q, dq;
    for (int j = 0; j < 6; ++j) {
      q[j] = u(rng);
      dq[j] = 1e-4 * u(rng);
    }
    const auto b0 = armBodies(arm, q, g), b1 = armBodies(arm, q + dq, g);
    for (std::size_t i = 0; i < kArmBodies; ++i) {
      EXPECT_LE((b1[i].a - b0[i].a).norm(), dq.cwiseAbs().dot(r));
      EXPECT_LE((b1[i].b - b0[i].b).norm(), dq.cwiseAbs().dot(r));
    }
  }
}

TEST(ArmCollision, PerBodySweepRadiiBoundEachBodysMotion) {
  // Finite-difference check of R_ij: each body's end points move by at most sum_j |dq_j| R_ij, and a
  // joint with R_ij = 0 does not move body i at all (it lies before the joint, or on its axis).
  const Ur10e arm;
  const ArmGeometry g;
  const std::array<JointVector, kArmBodies> r = bodySweepRadii(arm, g);
  const JointVector whole = sweepRadii(arm, g);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    JointVector q, dq;
    for (int j = 0; j < 6; ++j) {
      q[j] = u(rng);
      dq[j] = 1e-4 * u(rng);
    }
    const auto b0 = armBodies(arm, q, g), b1 = armBodies(arm, q + dq, g);
    for (std::size_t i = 0; i < kArmBodies; ++i) {
      const double bound = dq.cwiseAbs().dot(r[i]) + 1e-9;
      EXPECT_LE((b1[i].a - b0[i].a).norm(), bound) << i;
      EXPECT_LE((b1[i].b - b0[i].b).norm(), bound) << i;
      EXPECT_TRUE((r[i].array() <= whole.array() + 1e-9).all()) << i;  // never looser than the arm's
      for (int j = 0; j < 6; ++j) {
        if (r[i][j] > 0.0) continue;
        JointVector one = q;
        one[j] += 0.3;
        const Capsule c = armBodies(arm, one, g)[i];
        // The same segment (possibly reversed along its own axis), the same shape.
        EXPECT_LT(std::min((c.a - b0[i].a).norm() + (c.b - b0[i].b).norm(),
                           (c.a - b0[i].b).norm() + (c.b - b0[i].a).norm()),
                  1e-6)
            << "body " << i << " joint " << j;
      }
    }
  }
}

TEST(ArmCollision, CulledCheckAgreesWithTheReference) {
  // The culled per-body advancement and the reference (every body at every sample, exact FCL) must
  // agree on which moves touch, and on a configuration's clearance within FCL's 10 % bound.
  const Ur10e arm;
  const ArmGeometry g;
  const ArmObstacle obstacle = ArmObstacle::fromMesh(panel(Eigen::Vector3d(-800, 0, kD1), 120.0, 10.0));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int contacts = 0, clear = 0;
  for (int trial = 0; trial < 12; ++trial) {
    JointVector from, to;
    for (int j = 0; j < 6; ++j) {
      from[j] = 0.6 * u(rng);
      to[j] = 0.6 * u(rng);
    }
    from[0] = -0.9 + 0.2 * u(rng);
    to[0] = 0.9 + 0.2 * u(rng);
    const MoveClearance fast = obstacle.checkMove(arm, from, to, g);
    const MoveClearance ref = obstacle.checkMove(arm, from, to, g, {true});
    EXPECT_EQ(fast.contact, ref.contact) << trial;
    if (!ref.contact) {
      ++clear;
      EXPECT_GT(fast.minClearance, g.contactTolerance) << trial;
    } else {
      ++contacts;
    }
    // One configuration (a move of zero length is one sample): both report within [true, 1.1 true].
    for (const JointVector& q : {from, to}) {
      const double culled = obstacle.checkMove(arm, q, q, g).minClearance;
      const double exact = obstacle.checkMove(arm, q, q, g, {true}).minClearance;
      // GJK's tolerance (1e-6 relative) on both sides.
      EXPECT_GE(culled, exact - 1e-3) << trial;
      EXPECT_LE(culled, 1.1 * exact + 1e-3) << trial;
    }
  }
  EXPECT_GT(contacts, 2);
  EXPECT_GT(clear, 2);
}

TEST(ArmCollision, BadGeometryNamesTheOption) {
  ArmGeometry g;
  g.headRadius = -1;
  EXPECT_THROW(validate(g), ParameterError);
  g = {};
  g.floor = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(g), ParameterError);
  EXPECT_THROW(ArmObstacle::fromMesh(TriangleMesh{}), InputError);
}

}  // namespace
}  // namespace csfa
