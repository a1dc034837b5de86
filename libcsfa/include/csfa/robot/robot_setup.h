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
  JointVector lower = Ur10eOptions().lower;                      // joint limits, rad; default +-360 deg
  JointVector upper = Ur10eOptions().upper;
  MotionOptions motion;          // least motion, push-back, safe point, timing
  ArmGeometry geometry;          // the collision model: link and head radii, floor, contact tolerance
  bool checkCollisions = false;  // simulation: check every move against the true mesh (slow, see
                                 // robot/collision_model.h); default off
  bool avoidCollisions = false;  // plan moves against the discovered points (robot/transit_planner.h);
                                 // default off
  AvoidanceOptions avoidance;    // margin, seed and RRT-Connect budget of the avoidance
  bool enabled() const { return !model.empty(); }
};

// Fields by key, as describeFields(PlannerSetup&) (scan/planner_setup.h).
template <class Fields>
void describeFields(RobotSetup& o, Fields&& f) {
  f("robot", o.model, "Drive a robot through the scan (Section 3): ur10e");
  f("base", o.base, "X,Y,Z[,RX,RY,RZ]: robot base in world, mm, rotation vector in rad");
  f("motion_limit", o.motion.motionLimit,
    "Push back targets whose least joint motion exceeds this, rad (default: none)");
  f("motion_candidates", o.motion.candidates,
    "Targets tried from the top of the open list before a transit; >= 1");
  f("joint_weights", o.motion.weights, "W or W1,...,W6: weights of the joint motion cost sum w_j |dq_j|");
  f("tool_offset", o.toolOffset, "Tri-laser TCP distance along the flange z axis, mm; [0, 1000]");
  f("retract", o.motion.retractHeight, "Safe point height above the workspace top, mm; >= 0");
  f("joint_acceleration", o.motion.acceleration, "A or A1,...,A6: joint acceleration limits, rad/s^2; > 0");
  f("dwell", o.motion.dwell, "Time per measurement, s; >= 0");
  f("joint_min", o.lower, "Q or Q1,...,Q6: lower joint limits, rad");
  f("joint_max", o.upper, "Q or Q1,...,Q6: upper joint limits, rad");
  f("check_collisions", o.checkCollisions,
    "Check every robot move against the true mesh (metrics: collisions, min_clearance_mm, colliding_moves)");
  f("head_radius", o.geometry.headRadius, "Cradle and sensor head cylinder radius (collision model), mm");
  f("floor", o.geometry.floor, "World z of a table plane the arm must not touch, mm (default: none)");
  f("avoid_collisions", o.avoidCollisions,
    "Plan transits and blocked moves against the discovered points (OMPL RRT-Connect), the safe point "
    "only when planning fails");
  f("avoid_margin", o.avoidance.margin, "Clearance the arm keeps from every discovered point, mm; [0, 200]");
  f("plan_seed", o.avoidance.seed, "RRT-Connect sampling seed (same seed, same joint path)");
  f("plan_iterations", o.avoidance.iterations, "RRT-Connect iterations before a plan fails; [1, 1e6]");
}

// Throws ParameterError naming the option (robot options without --robot, a missing base, ...).
void validate(const RobotSetup& setup);
Ur10eOptions ur10eOptions(const RobotSetup& setup);

}  // namespace csfa
