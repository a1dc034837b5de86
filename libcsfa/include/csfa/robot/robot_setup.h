#pragma once
// What a user gives to put a robot in the loop (`--robot ur10e --base ...`), the same for a simulated
// scan, a replay and `csfa serve`.
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "csfa/robot/motion_policy.h"
#include "csfa/robot/transit_planner.h"
#include "csfa/robot/ur10e.h"

namespace csfa {

struct RobotSetup {
  std::string model;                      // "" = no robot (default), or "ur10e"
  std::optional<Eigen::Isometry3d> base;  // robot base in world (mm, rotation vector); required with a robot
  double toolOffset = defaultToolTransform().translation().z();  // TCP along the flange z axis, mm;
                                                                 // default 100 (the cradle); [0, 1000]
  JointVector lower = Ur10eOptions().lower;  // joint limits, rad; default +-360 deg, the elbow +-180
  JointVector upper = Ur10eOptions().upper;
  MotionOptions motion;          // least motion, push-back, safe point, timing
  ArmGeometry geometry;          // the collision model: link and head radii, floor, contact tolerance
  bool checkCollisions = false;  // simulation: check every move against the true mesh (slow, see
                                 // robot/collision_model.h); default off
  bool avoidCollisions = false;  // plan moves against the discovered points (robot/transit_planner.h);
                                 // default off
  AvoidanceOptions avoidance;    // margin, seed and RRT-Connect budget of the avoidance

  // Push-back threshold, rad; default: defaultMotionLimit() from the step, --kappa and the arm; 0 = none;
  // >= 0. motionOptions() resolves it into motion.motionLimit.
  std::optional<double> motionLimit;
  bool enabled() const { return !model.empty(); }
};

// Fields by key, as describeFields(PlannerSetup&) (scan/planner_setup.h).
template <class Fields>
void describeFields(RobotSetup& o, Fields&& f) {
  f("robot", o.model, "Drive a robot through the scan (Section 3): ur10e");
  f("base", o.base, "X,Y,Z[,RX,RY,RZ]: robot base in world, mm, rotation vector in rad");
  f("motion_limit", o.motionLimit,
    "Push back targets whose least joint motion exceeds this, rad; 0 = none (default: 1.5 x one step's "
    "motion, from the step, the curvature of --kappa or --auto-leaf and the arm; none with --online or "
    "--leaf)");
  f("motion_candidates", o.motion.candidates,
    "Targets tried from the top of the open list before a transit; >= 1");
  f("joint_weights", o.motion.weights, "W or W1,...,W6: weights of the joint motion cost sum w_j |dq_j|");
  f("joint_centring", o.motion.centring,
    "Weight of the joint-centring term sum w_j (q_j - c_j)^2 / h_j in the configuration choice; >= 0");
  f("convex_rule", o.motion.convexRule,
    "Convex parts: a step must also move the sensor no more than the stand-off along the normal");
  f("tool_offset", o.toolOffset, "Tri-laser TCP distance along the flange z axis, mm; [0, 1000]");
  f("retract", o.motion.retractHeight, "Safe point height above the workspace top, mm; >= 0");
  f("joint_acceleration", o.motion.acceleration, "A or A1,...,A6: joint acceleration limits, rad/s^2; > 0");
  f("dwell", o.motion.dwell, "Time per measurement, s; >= 0");
  f("joint_min", o.lower, "Q or Q1,...,Q6: lower joint limits, rad");
  f("joint_max", o.upper, "Q or Q1,...,Q6: upper joint limits, rad");
  f("check_collisions", o.checkCollisions,
    "Check every robot move against the true mesh (metrics: collisions, min_clearance_mm, colliding_moves, "
    "measuring_contacts, coverage_clear)");
  f("head_radius", o.geometry.headRadius, "Cradle and sensor head cylinder radius (collision model), mm");
  f("floor", o.geometry.floor, "World z of a table plane the arm must not touch, mm (default: none)");
  f("avoid_collisions", o.avoidCollisions,
    "Plan transits and blocked moves against the discovered points and the guessed surface just beyond "
    "them (OMPL RRT-Connect), the safe point only when planning fails; a target whose every IK branch "
    "touches them is tried at the stand-off +- --standoff-shift and tilted by --refused-tilt, and "
    "otherwise skipped (not measured: "
    "coverage drops where the wrist does not fit; metrics robot.avoidance.skipped_targets)");
  f("avoid_margin", o.avoidance.margin, "Clearance the arm keeps from every discovered point, mm; [0, 200]");
  f("avoid_frontier", o.avoidance.frontierSteps,
    "Guessed surface points per open-list target for the avoidance, 1..N steps out from its parent; "
    "[0, 10], 0 = none");
  f("measure_blocked", o.avoidance.measureBlocked,
    "With --avoid-collisions: measure a target with no clear IK branch anyway instead of skipping it "
    "(keeps coverage, collides at that pose)");
  f("standoff_shift", o.motion.standoffShift,
    "A measuring pose the robot refuses is tried at the stand-off + and - this, mm; [0, 10], 0 = off");
  f("refused_tilt", o.motion.refusedTilt,
    "Then with the sensor axis tilted by 1..--tilt-rings times this about the target (--tilt-directions "
    "directions), deg; [0, 45], 0 = off");
  f("revisit_tilt", o.motion.revisitTilt,
    "Targets skipped, or whose shifted or tilted pose read nothing, are tried once more when the open list "
    "is empty, with the mean normal of the discovered points round them, tilted in steps of this up to "
    "--tilt-rings x --refused-tilt; deg; [0, 45], 0 = no revisits");
  f("avoid_views", o.avoidance.camera.views,
    "Range camera views of the cell before the scan, whose hits join the avoidance obstacle: one above "
    "the workspace, the rest around it alternately 45 deg above and 30 deg below; [0, 64], 0 = none");
  f("avoid_view_every", o.avoidance.camera.every,
    "A wrist range camera view along the tool axis after every N-th measured probe; 0 = none");
  f("view_rays", o.avoidance.camera.rays, "Range camera rays per side of its square grid; [2, 1024]");
  f("view_fov", o.avoidance.camera.fov, "Range camera full view angle, deg; (0, 170]");
  f("view_range", o.avoidance.camera.range, "Range camera's farthest hit, mm; (0, 1e5]");
  f("view_noise", o.avoidance.camera.noise,
    "Range camera range noise sigma, mm (seeded by --plan-seed); [0, 20]");
  f("view_cell", o.avoidance.camera.cell, "Range camera points kept one per cell of this size, mm; (0, 100]");
  f("tilt_rings", o.motion.tiltRings,
    "Refused poses are tilted by 1..N x --refused-tilt in turn; [1, 4], N x tilt <= 60 deg");
  f("tilt_directions", o.motion.tiltDirections, "Directions per tilt, evenly round the normal; [1, 16]");
  f("refused_seen", o.motion.refusedSeen,
    "A skipped target hands the planner up to N points the range camera saw within 3 steps of it that "
    "the scan has not reached, so the surface past where the wrist does not fit is still scanned; "
    "[0, 64], 0 = off");
  f("plan_seed", o.avoidance.seed, "RRT-Connect sampling seed (same seed, same joint path)");
  f("plan_iterations", o.avoidance.iterations, "RRT-Connect iterations before a plan fails; [1, 1e6]");
}

// Throws ParameterError naming the option (robot options without --robot, a missing base, ...).
void validate(const RobotSetup& setup);
Ur10eOptions ur10eOptions(const RobotSetup& setup);

// The default push-back threshold: 1.5 x the joint motion of one step of the scan,
//   limit = 1.5 sqrt(2) d [ (1 + s kappa) G_t + kappa G_r ]  rad,
// d the step, kappa the part's curvature (0 if not known), s the stand-off. A step moves the target at
// most sqrt(2) d along the surface (a diagonal neighbour) and turns its normal by at most kappa sqrt(2) d;
// the sensor origin then moves (1 + s kappa) times as far. G_t = 2 sqrt(a2^2 + a3^2) / (|a2| |a3|) =
// 1 / 209 mm is the joint motion per mm of the tool moving at fixed orientation, with the elbow at a
// right angle: along the arm, the elbow turns by R / (|a2| |a3|) per mm (R = sqrt(a2^2 + a3^2), the
// shoulder-wrist distance) and the shoulder and the wrist pitch joint share as much again to keep the
// direction and the orientation; across the arm the base turns by 1 / R per mm, and the wrist the
// same back, less. G_r = 1 + (d6 + tool offset) G_t is the motion per rad of turning the tool: the wrist
// turns, and the arm moves the wrist back by the (d6 + tool offset) lever. The margin 1.5 lets every
// ordinary step through and pushes back moves of about two steps or more. (With a2, a3, d6 of the
// UR10e and the 100 mm cradle: 0.0305 rad at d = 3 mm on a flat part; 0.262 rad at d = 3 mm,
// kappa = 1/60 mm, s = 30 mm.)
double defaultMotionLimit(double step, double kappa, double standoff, double toolOffset);
// setup.motion with motionLimit resolved: setup.motionLimit if given (0: none), else the default for
// the scan's step, curvature and stand-off. Without a curvature (--online, --leaf) there is no default:
// a step's turn of the normal is then unbounded, and a flat part's limit (kappa = 0) pushes back most
// steps on curved parts (measured with --online at d = 3 mm: the sphere's UR10e scan time 5.0x, the
// bowl's 2.8x, with thousands of transits), so the limit stays off unless given.
MotionOptions motionOptions(const RobotSetup& setup, double step, std::optional<double> kappa,
                            double standoff);

}  // namespace csfa
