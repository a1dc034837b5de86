#pragma once
// Avoidance from what is known (`--avoid-collisions`): the arm's moves planned against the points the
// scan has discovered so far, never against the mesh (the simulation's truth, robot/collision_model.h).
//
//   * The obstacle is the discovered point cloud, each point grown by AvoidanceOptions::margin: the
//     sensor's footprint (the beams land up to a beam radius from the reading's point) and the
//     unmeasured surface between neighbouring points (up to d / sqrt 2 from the nearest one). Between
//     and behind the points nothing is known; the margin is what keeps the arm out of that.
//   * Unknown space is treated conservatively by the check itself: a configuration or move counts as
//     clear only when a lower bound on its clearance says so (the conservative advancement of
//     collision_model.h with every point a sphere of radius margin), never by interpolation.
//   * Just beyond the frontier the surface is not known, but the planner has guessed it: every target
//     it puts on the open list (Planner::lastPushed) is a point a step d from the point it came from,
//     on that point's tangent plane. AvoidanceOptions::frontierSteps of those guesses along the same
//     line (the target itself, then 2d, 3d, ... out) join the obstacle as points like the discovered
//     ones (expect()), so that the arm keeps the margin from the surface it is about to discover too.
//     They stay when the real surface turns away (a guess beyond an edge): conservative.
//   * Environmental sensing (AvoidanceOptions::camera, robot/range_camera.h): the surface the scan has
//     not reached yet is what the arm touched at measuring poses clear of everything discovered (the
//     bowl's far wall and rim, the wall beyond an inner corner). A coarse range camera's points join
//     the obstacle like the discovered ones: views of the cell taken once before the scan, and
//     optionally wrist views every N measured probes. Its rays are cast at the scene (in simulation
//     the true mesh, as every sensor's); the avoidance sees only the points they return. What no view
//     sees (occluded, beyond the range) is unknown as before.
//   * The measuring pose (Robot::admit, asked by the motion policy before a target is taken): a
//     configuration inside the grown points is replaced by the IK branch of the same tool pose that is
//     clear of them with the least motion plus the joint-centring term (MotionOptions::centring, as the
//     policy chooses; branch_changes); when no branch is clear the pose is refused, and the
//     policy tries the stand-off +- MotionOptions::standoffShift, then the axis tilted by
//     1..MotionOptions::tiltRings x MotionOptions::refusedTilt about the target, and then skips the target:
//     it is reported to the planner as a probe with no data and counted in skippedTargets (the surface there
//     is what the arm cannot measure without touching what it has seen), and the camera's points near
//     it that the scan has not discovered go on as targets (seenSurface, MotionOptions::refusedSeen). With
//     AvoidanceOptions::measureBlocked such a target is measured anyway, as decided (blockedTargets),
//     which keeps coverage and leaves the collisions at the measuring pose.
//   * Every move the motion policy decides is checked as a straight line in joint space. A clear one is
//     executed as it is; a blocked one (and every transit, which would go through the safe point) is
//     planned with OMPL's RRT-Connect in joint space, within a box around its two ends, and the path
//     shortened greedily (from each waypoint to the farthest later one in reach by a clear straight
//     line). A transit goes direct when planning succeeds and through the safe point only when it fails;
//     a blocked step that cannot be planned is executed straight (reported in planningFailures).
//   * Determinism: RRT-Connect samples from a generator seeded with AvoidanceOptions::seed plus the index
//     of the plan in the scan, its trees search nearest neighbours linearly (ties by insertion order), it
//     stops after a number of iterations (no clock), and the shortening is deterministic. The same seed
//     gives the same joint path.
// OMPL stays in src/robot/transit_planner.cpp.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "csfa/planner/planner.h"
#include "csfa/robot/collision_model.h"
#include "csfa/robot/motion_policy.h"
#include "csfa/robot/range_camera.h"
#include "csfa/robot/robot.h"

namespace csfa {

struct AvoidanceOptions {
  double margin = 10.0;           // clearance kept from every discovered point, mm; default 10; [0, 200]
  std::uint64_t seed = 1;         // RRT-Connect sampling seed (plan k of a scan uses seed + k)
  std::size_t iterations = 4000;  // RRT-Connect iterations before a plan counts as failed; [1, 1e6]
  double range = 0.25;            // RRT-Connect's longest step in joint space (Euclidean), rad; (0, 6.3]
  double window = 1.5;            // sampling box: the two ends' box grown by this per joint, rad, within
                                  // the joint limits; (0, 6.3]
  std::size_t frontierSteps = 1;  // guessed surface points per open-list target, at 1..n steps out from
                                  // its parent (1: the target itself); default 1; [0, 10], 0 = none
  bool measureBlocked = false;    // measure targets with no clear IK branch anyway (no skipping);
                                  // default off
  RangeCameraOptions camera;      // environmental sensing: the range camera's views join the obstacle
};
void validate(const AvoidanceOptions& options);  // throws ParameterError naming the option

// The discovered points as an obstacle for the arm, every point a sphere of radius `margin`. It only
// grows (add), as the planner's discovered points do. Move-only.
class PointObstacle {
 public:
  explicit PointObstacle(double margin);
  PointObstacle(PointObstacle&&) noexcept;
  PointObstacle& operator=(PointObstacle&&) noexcept;
  ~PointObstacle();

  // Appends points (the obstacle only grows).
  void add(std::span<const Eigen::Vector3d> points);
  std::size_t size() const;
  // Clearance of the body at q to the grown points (and the floor), mm; 0 inside. Infinite when empty.
  double clearance(const Ur10e& robot, const JointVector& q, const ArmGeometry& geometry) const;
  // The straight joint-space move from -> to, by conservative advancement against the grown points.
  MoveClearance checkMove(const Ur10e& robot, const JointVector& from, const JointVector& to,
                          const ArmGeometry& geometry) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct TransitPlan {
  bool planned = false;           // a path clear of the obstacle was found
  std::vector<JointVector> path;  // from, waypoints..., to (when planned), rad
  std::size_t rawWaypoints = 0;   // RRT-Connect's path length before shortening (configurations)
};

// A joint-space path from `from` to `to` clear of `obstacle` (RRT-Connect, then shortened). Not planned
// when either end is not clear or the iterations run out.
TransitPlan planTransit(const Ur10e& robot, const JointVector& from, const JointVector& to,
                        const PointObstacle& obstacle, const ArmGeometry& geometry,
                        const AvoidanceOptions& options, std::uint64_t seed);

// What a scan's motion policy needs to avoid (scan/drive.h).
struct AvoidanceSetup {
  ArmGeometry geometry;
  AvoidanceOptions options;
  const RayCaster* scene = nullptr;  // what the range camera images (simulation: the true mesh, which
                                     // only the camera's rays see); none: no camera views
};

// The robot seen by the motion policy when avoiding: it checks every move against the discovered points
// and executes it straight, as a planned path, or (a transit whose planning fails) through the safe point.
class AvoidingRobot : public Robot {
 public:
  // `discovered` returns the planner's discovered points (read at every move). With a scene and
  // AvoidanceOptions::camera.views, the cell views of `workspace` are taken here, before the scan.
  AvoidingRobot(Robot& arm, const AvoidanceSetup& setup, const MotionOptions& motion,
                std::function<const std::vector<Eigen::Vector3d>&()> discovered, const Aabb& workspace = {});
  const Ur10e& kinematics() const override { return arm_.kinematics(); }
  JointVector configuration() const override { return arm_.configuration(); }
  void execute(const RobotMove& move) override;
  // `q` when it is clear of the grown points, else the clear IK branch of its tool pose with the least
  // motion plus centring term, else nothing (or `q` with AvoidanceOptions::measureBlocked).
  std::optional<JointVector> admit(const JointVector& q) override;
  // The camera's points near `near` the scan has not discovered (Robot::seenSurface).
  std::vector<SeenPoint> seenSurface(const Eigen::Vector3d& near, double radius, double apart,
                                     std::size_t most) override;
  // After a measured probe: the targets the planner just put on the open list (their guessed surface
  // joins the obstacle), and every AvoidanceOptions::camera.every-th call a wrist view from the pose.
  void expect(std::span<const Hypothesis> pushed);
  // The policy's report with the moves as executed (waypoints added, safe points taken out where the
  // transit was planned), their travel, time and unwinds (countUnwinds), and the avoidance figures.
  void finish(RobotScanReport& report);

 private:
  void run(const JointVector& to, MoveKind kind, std::int64_t probe);
  void plannedOrStraight(const RobotMove& move);
  // `target`, or the IK branch of its tool pose clear of the grown points that admit() would take.
  JointVector clearBranch(const JointVector& target);
  std::optional<JointVector> clearConfiguration(const JointVector& target) const;
  void syncDiscovered();  // adds the discovered points not yet in the obstacle

  Robot& arm_;
  AvoidanceSetup setup_;
  MotionOptions motion_;
  std::function<const std::vector<Eigen::Vector3d>&()> discovered_;
  PointObstacle obstacle_;
  std::size_t discoveredTaken_ = 0;  // discovered points already in obstacle_
  std::vector<Eigen::Vector3d> guessed_;
  std::optional<RangeCamera> camera_;
  void addView(const CameraView& v);
  std::vector<Eigen::Vector3d> seen_, seenNormals_;  // the camera's points and their normals
  std::vector<bool> seenUsed_;                       // handed out by seenSurface (or found discovered)
  std::size_t expected_ = 0;                         // calls of expect()
  JointVector initial_;
  std::optional<RobotMove> pendingSafePoint_;
  std::vector<RobotMove> executed_;
  AvoidanceReport report_;
};

}  // namespace csfa
