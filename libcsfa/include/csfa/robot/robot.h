#pragma once
// The robot seam (DESIGN.md, "Data flow"): the arm that carries the sensor. The motion policy
// (robot/motion_policy.h) plans with its kinematics and tells it every move it decides, joint
// configuration and kind (a step, a push-back pick, the safe point and the transit from it), before
// the sensor is asked to measure. A simulated UR10e follows them; a real driver would execute them.
// Before a target is taken, the policy asks the robot whether it may measure from the configuration it
// chose (admit): an arm that knows its obstacles may answer with another configuration of the same
// tool pose, or refuse the pose.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "csfa/robot/ur10e.h"

namespace csfa {

enum class MoveKind {
  Start,         // the configuration at the operator's start pose (no motion counted)
  Step,          // the top of the open list was within the motion limit
  PushBackPick,  // a deeper hypothesis taken after pushing back the ones above it
  SafePoint,     // retract to the safe point (first half of a transit)
  Transit,       // from the safe point (or direct, if it is out of reach) to the target
};
std::string toString(MoveKind kind);  // "start", "step", "push_back_pick", "safe_point", "transit"

struct RobotMove {
  JointVector q;  // configuration reached, rad
  MoveKind kind = MoveKind::Step;
  double cost = 0.0;        // weighted motion of this move
  double seconds = 0.0;     // duration of this move, s
  std::int64_t probe = -1;  // index into ScanResult::probes (-1 for Start / SafePoint)
};

class Robot {
 public:
  virtual ~Robot() = default;
  // What the motion policy solves inverse kinematics with.
  virtual const Ur10e& kinematics() const = 0;
  // Where the arm is now, rad.
  virtual JointVector configuration() const = 0;
  // Moves the arm to move.q (a real driver returns once the move is done).
  virtual void execute(const RobotMove& move) = 0;
  // Whether the arm may measure at `q` (a configuration the motion policy chose for a target's tool
  // pose, not yet moved to): `q` itself, another configuration of the same tool pose, or nothing when
  // the arm refuses the pose (MotionPolicy then tries another stand-off or skips the target). Default:
  // `q`, every reachable pose is taken.
  virtual std::optional<JointVector> admit(const JointVector& q) { return q; }
  // Surface the arm's own environmental sensing has seen within `radius` of `near` and the scan has not
  // discovered (no discovered point within `apart`), nearest first, at most `most`, each point handed
  // out once: where a scan can go on from a target it skipped. Default: none (no such sensing).
  struct SeenPoint {
    Eigen::Vector3d point, normal;  // mm; unit, towards the side it was seen from
  };
  virtual std::vector<SeenPoint> seenSurface(const Eigen::Vector3d& near, double radius, double apart,
                                             std::size_t most) {
    (void)near, (void)radius, (void)apart, (void)most;
    return {};
  }
};

// A simulated UR10e: it is where it was last told to go.
class SimulatedUr10e : public Robot {
 public:
  SimulatedUr10e(const Ur10eOptions& options, const JointVector& home) : kinematics_(options), q_(home) {}
  const Ur10e& kinematics() const override { return kinematics_; }
  JointVector configuration() const override { return q_; }
  void execute(const RobotMove& move) override { q_ = move.q; }

 private:
  Ur10e kinematics_;
  JointVector q_;
};

}  // namespace csfa
