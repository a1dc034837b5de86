#pragma once
// CSFA with the UR10e in the loop (Section 3 of Poole et al. 2021 and Algorithm 2, lines 10-11): every
// hypothesis goes through inverse kinematics before the robot moves.
//
//   * Unreachable (no IK solution within the joint limits): recorded in RobotScanReport::unreachable and
//     reported to the planner as a probe with no data, so the scan terminates and nothing is silently
//     dropped. It hypothesises no neighbours: the surface beyond it is what the robot cannot scan.
//   * Least motion: of all configurations (8 IK branches x the 2 pi turns within the limits, the free
//     roll about the tool axis solved through q6 for the axial tool), the one minimising the weighted
//     joint motion  cost = sum_j w_j |q_j - q_j(current)|  (MotionOptions::weights) is taken.
//   * Motion threshold, push-back: a hypothesis whose least cost exceeds MotionOptions::motionLimit is
//     set aside and the next one popped, up to MotionOptions::candidates (K) hypotheses. The first one
//     within the limit is probed (a "push-back pick"); the ones set aside go back on the open list in
//     their original order, *beneath* the up-to-four hypotheses that the probe just taken adds (they
//     move deeper by the new hypotheses: the robot finishes the patch it is on before coming back).
//   * Only large motions left (K candidates, or the whole open list, all over the limit): the smallest is
//     taken and the robot travels through a safe retract point: tool pointing down (-z) above the centre
//     of the workspace box, MotionOptions::retractHeight above its top. If the safe point itself is out
//     of reach the transit goes direct (counted in transitsWithoutSafePoint).
// Each loop iteration probes exactly one hypothesis (or consumes one unreachable), so the planner's
// termination bound (probes <= workspace leaves, consuming rule) is kept; IK runs at most K times per
// probe plus once per unreachable hypothesis.
//
// Scan time: every move is a synchronous joint move; each joint follows a trapezoidal velocity profile
// with its own speed and acceleration limit, and the move takes the longest joint time. Each probe adds
// MotionOptions::dwell (measurement settle time).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "csfa/planner/csfa.h"
#include "csfa/robot/ur10e.h"

namespace csfa {

struct TriangleMesh;
struct SimulatedScanOptions;
struct SimulatedScan;

JointVector ur10eSpeedLimits();  // rad/s: 120 deg/s for base and shoulder, 180 deg/s for the others

struct MotionOptions {
  JointVector weights = JointVector::Ones();  // w_j of the motion cost sum_j w_j |dq_j|; default 1 each
                                              // (plain joint-space L1, rad); >= 0, not all zero
  double motionLimit = std::numeric_limits<double>::infinity();  // push-back threshold on the cost, rad;
                                                                 // default none (inf); > 0
  std::size_t candidates = 8;    // K: hypotheses tried from the top of the open list before the
                                 // smallest motion is taken via the safe point; default 8; >= 1
  double retractHeight = 100.0;  // safe point height above the workspace box top, mm; default 100; >= 0
  JointVector speed = ur10eSpeedLimits();                 // per-joint speed limit, rad/s; > 0
  JointVector acceleration = JointVector::Constant(4.0);  // per-joint acceleration, rad/s^2; default 4; > 0
  double dwell = 0.05;  // time per measurement (settle + read), s; default 0.05; >= 0
  JointVector home = (JointVector() << 0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966,
                      -1.5707963267948966, 0.0)
                         .finished();  // configuration the start pose's branch is chosen nearest to, rad
};
void validate(const MotionOptions& options);  // throws ParameterError naming the option

// Weighted joint motion between two configurations.
double motionCost(const JointVector& from, const JointVector& to, const JointVector& weights);
// Duration of one synchronous move with trapezoidal per-joint profiles, s.
double moveSeconds(const JointVector& from, const JointVector& to, const JointVector& speed,
                   const JointVector& acceleration);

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

struct RobotScanReport {
  std::vector<RobotMove> moves;              // in execution order
  std::vector<SensorPose> targets;           // tool poses visited by the robot, in probe order
  std::vector<Eigen::Vector3d> unreachable;  // hypothesis points with no configuration
  std::size_t reachable = 0;                 // probes the robot executed
  std::size_t pushBacks = 0;                 // hypotheses set aside and reinserted
  std::size_t pushBackPicks = 0;             // probes of a hypothesis below the top of the open list
  std::size_t transits = 0;                  // moves through the safe point (or direct when unreachable)
  std::size_t transitsWithoutSafePoint = 0;  // transits that went direct: the safe point is out of reach
  std::size_t unwinds = 0;                   // moves in which a joint turns by more than pi (a joint
                                             // at its limit unwinding, or an IK branch change)
  bool startReachable = false;
  JointVector travel = JointVector::Zero();  // total |dq| per joint, rad
  double weightedTravel = 0.0;               // sum of move costs
  double motionSeconds = 0.0;                // sum of move durations, s
  double dwellSeconds = 0.0;                 // probes x dwell, s
  double totalSeconds() const { return motionSeconds + dwellSeconds; }
};

struct RobotScanResult {
  ScanResult scan;
  RobotScanReport robot;
};

// The robot-aware counterpart of runCsfa(). Throws InputError when the start pose is reachable but its
// probe sees no surface (like runCsfa); an unreachable start gives an empty scan, not an exception.
RobotScanResult runRobotCsfa(Sensor& sensor, const Hypothesis& start, const CsfaOptions& options,
                             const Ur10e& robot, const MotionOptions& motion,
                             const ProgressCallback& progress = {}, std::size_t progressEvery = 100000);

struct RobotSimulatedScan {
  RobotScanReport robot;
  // The surface the robot's reach leaves uncovered: ground-truth samples (the coverage sampling) not
  // within d of a discovered point whose nearest probe target is an unreachable one. Zero when every
  // target was reachable; the whole part when the start is out of reach.
  std::size_t unreachableSamples = 0;
  double unreachableArea = 0.0;  // mm^2: their share of the ground truth x mesh area
};

// simulateScan() with runRobotCsfa() as its driver; `out` receives the scan as simulateScan() returns
// it. The unreachable area needs options.evaluate (else it stays 0).
RobotSimulatedScan simulateRobotScan(const TriangleMesh& mesh, const SimulatedScanOptions& options,
                                     const Ur10eOptions& robot, const MotionOptions& motion,
                                     SimulatedScan& out);

// joints.csv: one row per move: index,kind,probe,q1..q6 (rad),cost,seconds.
void writeJointsCsv(const std::filesystem::path& path, const RobotScanReport& report);
// path_robodk.csv: one row per visited target, x,y,z,i,j,k: TCP position (mm) and tool z axis (the beam
// direction, unit), no header (RoboDK's curve import format).
void writeRoboDkCsv(const std::filesystem::path& path, const RobotScanReport& report);

// Parses "Q1,Q2,Q3,Q4,Q5,Q6" (six numbers); throws ParameterError naming `option`.
JointVector parseJointVector(const std::string& text, const std::string& option);

// Parses "X,Y,Z[,RX,RY,RZ]" (mm, and a rotation vector in rad: axis * angle) into a pose; throws
// ParameterError naming `option`.
Eigen::Isometry3d parsePose(const std::string& text, const std::string& option);

}  // namespace csfa
