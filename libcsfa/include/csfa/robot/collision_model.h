#pragma once
// The UR10e's body as capsules plus the tri-laser cradle, and the clearance of a move to an obstacle
// (FCL, kept in src/robot/collision_model.cpp).
//
// Body, from the published dimensions (DH table in robot/ur10e.h; UR10e datasheet: base 190 mm wide,
// joint housings of the shoulder and elbow about 150-180 mm, wrist about 120 mm). Each link is a
// capsule (segment + radius) on the DH frames:
//   base column   frame 0 -> frame 1 (d1 along z0), a flat-ended cylinder   radius shoulderRadius
//   shoulder      frame 1 -> frame 1 + s z1 (s = shoulderOffset, along the joint 2 axis)
//   upper arm     frame 1 + s z1 -> frame 2 + s z2 (a2)
//   elbow         frame 2 + s z2 -> frame 2 + e z2 (e = s - elbowOffset)    radius elbowRadius
//   forearm       frame 2 + e z2 -> frame 3 + e z3 (a3)
//   wrist 1       frame 3 + e z3 -> frame 4 (= frame 3 + d4 z3)             radius wristRadius
//   wrist 2       frame 4 -> frame 5 (d5), wrist 3  frame 5 -> frame 6 (d6, the flange)
// The lateral offsets s = 176 mm and elbowOffset = 137 mm are the physical ones behind d4 = 174.15 mm
// (the DH table folds them into d4). The cradle and sensor head are one solid cylinder (flat end) from
// the flange to the TCP, radius headRadius: the sensor reads from the TCP, `standoff` (30 mm) above the
// surface, so the beams between the head and the part are not part of the body; the head itself must
// not touch. An optional horizontal floor (table) plane is checked for every body but the base column.
//
// A move is the straight line in joint space from one configuration to the next (what a synchronous
// joint move follows). Sampling: conservative advancement. Any point of the body moves, per unit of the
// move parameter t in [0, 1], by at most  S = sum_j |dq_j| R_j  mm, where R_j bounds the distance from
// joint j's axis of any point of the bodies beyond it (the rigid chain length from a point on the axis
// to the TCP plus the largest radius; configuration independent). At a sample with clearance c the next
// sample is taken at t + max(c, contactTolerance) / S: no point of the body can have reached the
// obstacle in between, so a contact is never skipped. A sample whose clearance is below
// contactTolerance is a contact and ends the check of that move (its minimum clearance is then the
// contact's); otherwise the last sample is the move's end. FCL is asked for the distance within 10 %
// (it prunes its BVH: reported d in [d_true, 1.1 d_true]); the advancement steps by d / 1.1.
//
// What makes the check cheap (MoveCheckOptions, default; `reference` keeps the plain form above as the
// baseline of bench/collision.cpp and the oracle of the tests):
//   * Per-body advancement. Body i is moved only by the joints before it, and not by a joint whose axis
//     it lies on (the base column by q1, the shoulder by q2, the elbow by q3, wrist 1 by q4, wrist 2 by
//     q5, wrist 3 and the head by q6 for an axial tool): S_i = sum_j |dq_j| R_ij with R_ij the chain
//     length from joint j's axis to the body's far end plus its radius. Its clearance at t' is at least
//     c_i(t) - S_i |t' - t|, so the next sample is at t + min_i c_i / S_i.
//   * The previous clearance as a lower bound. A body is queried again only when that bound has fallen
//     below half its last queried clearance, or when it holds the sample's minimum (so every reported
//     minimum is a queried one).
//   * Culling. A body whose box lies farther from the mesh's box than the current minimum is not
//     queried: the box distance is its lower bound.
//   * The 10 % bound really prunes: FCL stops a BVH branch only when both its absolute and its relative
//     error test pass, and with the default absolute error 0 every branch nearer than the best is
//     opened (exact distance); the reference path keeps that.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "csfa/mesh/triangle_mesh.h"
#include "csfa/robot/robot.h"
#include "csfa/robot/ur10e.h"

namespace csfa {

struct ArmGeometry {
  double shoulderRadius = 90.0;   // base column, shoulder and upper arm, mm; default 90; > 0
  double elbowRadius = 75.0;      // elbow and forearm, mm; default 75; > 0
  double wristRadius = 60.0;      // wrist 1-3, mm; default 60; > 0
  double shoulderOffset = 176.0;  // s: upper arm offset along the joint 2 axis, mm; default 176
  double elbowOffset = 137.0;     // forearm offset back from the upper arm along the joint 3 axis, mm
  double headRadius = 30.0;       // cradle and sensor head cylinder radius, mm; default 30; (0, 200]
  std::optional<double> floor;    // world z of a horizontal table plane, mm; default none
  double contactTolerance = 0.5;  // clearance below this is a contact, mm; default 0.5; > 0
};
void validate(const ArmGeometry& geometry);  // throws ParameterError naming the option

struct Capsule {
  Eigen::Vector3d a, b;  // segment end points in world, mm
  double radius = 0.0;   // mm
  bool flat = false;     // a cylinder with flat ends (the head) rather than a capsule
  bool onFloor = false;  // the base column: stands on the floor, not checked against it
};
inline constexpr std::size_t kArmBodies = 9;  // the eight links above and the head
// The body at configuration q, in world (robot.options(): base and tool).
std::array<Capsule, kArmBodies> armBodies(const Ur10e& robot, const JointVector& q,
                                          const ArmGeometry& geometry);
// R_j of the header comment, mm.
JointVector sweepRadii(const Ur10e& robot, const ArmGeometry& geometry);
// R_ij of the per-body advancement (header comment), mm; row i is body i of armBodies(), 0 where joint j
// does not move it.
std::array<JointVector, kArmBodies> bodySweepRadii(const Ur10e& robot, const ArmGeometry& geometry);
// Distance from point p to segment [a, b], mm.
double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

struct MoveCheckOptions {
  bool reference = false;  // the baseline: every body queried at every sample with exact FCL pruning, one
                           // sweep bound S for the whole arm; default off (the culled check)
};

struct MoveClearance {
  double minClearance = 0.0;  // smallest sampled clearance of the body, mm (<= 0 reported as 0)
  bool contact = false;       // some sample came within contactTolerance
  std::size_t samples = 0;    // configurations checked
};

// An obstacle for the arm: the true mesh (the simulation's ground truth). Move-only; holds the FCL
// model.
class ArmObstacle {
 public:
  static ArmObstacle fromMesh(const TriangleMesh& mesh);
  ArmObstacle(ArmObstacle&&) noexcept;
  ArmObstacle& operator=(ArmObstacle&&) noexcept;
  ~ArmObstacle();

  // Smallest distance of the bodies to the obstacle and the floor, mm (0 when touching or inside).
  double clearance(const std::array<Capsule, kArmBodies>& bodies, const ArmGeometry& geometry) const;
  double clearance(const Ur10e& robot, const JointVector& q, const ArmGeometry& geometry) const;
  // The same for one body alone (e.g. the head at a tool pose, before any configuration is solved).
  double clearance(const Capsule& body, const ArmGeometry& geometry) const;
  // The move from -> to sampled by conservative advancement (header comment).
  MoveClearance checkMove(const Ur10e& robot, const JointVector& from, const JointVector& to,
                          const ArmGeometry& geometry, const MoveCheckOptions& options = {}) const;

 private:
  struct Impl;
  explicit ArmObstacle(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The true collisions of a scan's moves (metrics.json "robot": collisions, min_clearance_mm,
// colliding_moves, measuring_contacts, contact_probes, coverage_clear). Move i goes from move i-1's
// configuration to move i's; move 0 (the start) is checked where it stands.
struct ScanCollisions {
  std::size_t collisions = 0;               // moves with a contact
  double minClearance = 0.0;                // smallest sampled clearance over all moves, mm
  std::vector<std::size_t> collidingMoves;  // indices into the moves (joints.csv's index column)
  std::size_t samples = 0;                  // configurations checked
  // The measuring configurations (moves that end at a probe) in contact with the mesh: a real arm would
  // have been inside the part when it took those readings (metrics.json "robot": measuring_contacts).
  std::size_t measuringContacts = 0;
  std::vector<std::int64_t> contactProbes;  // their probe indices, ascending, each once
  // Coverage by the points read at measuring configurations clear of the mesh (evaluateScan fills it;
  // metrics.json "robot": coverage_clear): what a scan keeps of its coverage without the readings a real
  // arm could not have taken. Equals the coverage when no measuring configuration touches.
  double clearCoverage = 0.0;
  double seconds = 0.0;  // wall time of the check, s
};
// What the avoidance (`--avoid-collisions`, robot/transit_planner.h) did in a scan (metrics.json
// "robot": "avoidance").
struct AvoidanceReport {
  std::size_t checkedMoves = 0;      // moves checked against the discovered points
  std::size_t blockedMoves = 0;      // of those, straight lines that came within the margin
  std::size_t plannedTransits = 0;   // transits planned direct (the safe point left out)
  std::size_t plannedMoves = 0;      // blocked steps replaced by a planned path
  std::size_t viaSafePoint = 0;      // transits through the safe point: their planning failed
  std::size_t planningFailures = 0;  // plans that failed (transits and blocked steps)
  std::size_t waypoints = 0;         // configurations added between a move's ends
  std::size_t branchChanges = 0;     // targets reached by another IK branch (the decided one not clear)
  std::size_t blockedTargets = 0;    // targets measured with no IK branch clear of the discovered points
                                     // (AvoidanceOptions::measureBlocked)
  std::size_t skippedTargets = 0;    // targets not measured: no clear IK branch at any stand-off tried
  std::size_t shiftedStandoffs = 0;  // targets measured at a shifted stand-off (MotionOptions::standoffShift)
  std::size_t tiltedPoses = 0;       // targets measured with a tilted axis (MotionOptions::refusedTilt)
  std::size_t guessedPoints = 0;     // guessed surface points beyond the frontier in the obstacle
  std::size_t cameraViews = 0;       // range camera views taken (robot/range_camera.h)
  std::size_t cameraPoints = 0;      // their points in the obstacle (after thinning)
  std::size_t seenTargets = 0;       // targets handed to the planner from camera points near skipped
                                     // ones (MotionOptions::refusedSeen)
  std::size_t revisitedTargets = 0;  // misses tried again when the open list was empty
                                     // (MotionOptions::revisitTilt)
  bool startRefused = false;         // no pose at the start was clear: the scan began from a skip
  double planningSeconds = 0.0;      // wall time spent checking and planning, s
};

ScanCollisions checkMoves(const ArmObstacle& obstacle, const Ur10e& robot,
                          const std::vector<RobotMove>& moves, const ArmGeometry& geometry,
                          const MoveCheckOptions& options = {});

}  // namespace csfa
