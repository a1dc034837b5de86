#pragma once
// CSFA with the UR10e in the loop (Section 3 of Poole et al. 2021 and Algorithm 2, lines 10-11): every
// hypothesis goes through inverse kinematics before the robot moves.
//
//   * Unreachable (no IK solution within the joint limits): recorded in RobotScanReport::unreachable and
//     reported to the planner as a probe with no data, so the scan terminates and nothing is silently
//     dropped. It hypothesises no neighbours: the surface beyond it is what the robot cannot scan.
//   * Refused by the robot (Robot::admit; with --avoid-collisions: no IK branch of the tool pose is
//     clear of the discovered points, robot/transit_planner.h): the same tool axis at the stand-off
//     +MotionOptions::standoffShift, then -standoffShift, is asked for (counted in shiftedStandoffs);
//     the sensor then measures from the pose the robot takes, so a reading outside the sensor's range
//     window is no data, as anywhere else. Then the sensor axis tilted by k x MotionOptions::refusedTilt
//     (k = 1..tiltRings) about the target point, towards tiltDirections tangent directions evenly
//     round the normal (four: n.unitOrthogonal(), n x that, and their negatives; counted in
//     tiltedPoses): the axis still passes through the target, and the reading is the sensor's at that
//     pose (the point where the axis meets the surface, its normal from the beams). When the robot
//     refuses all of them the target is skipped: recorded in RobotScanReport::refused and reported to
//     the planner as a probe with no data, like an unreachable one (consumed, so the termination bound
//     below holds). The robot's seen surface near it (Robot::seenSurface: up to refusedSeen points
//     within 3 steps that no discovered point is within a step of, each handed out once) then goes on
//     the open list as targets (hypothesisedBeyond), so that the surface beyond is reached from another
//     side. A configuration the robot answers with instead (another IK branch) is the one moved to,
//     and its motion is the cost. The start pose is asked for like a target (startRefused when no pose
//     there is clear).
//   * Least motion: of all configurations (8 IK branches x the 2 pi turns within the limits, the free
//     roll about the tool axis solved through q6 for the axial tool), the one minimising the weighted
//     joint motion  cost = sum_j w_j |q_j - q_j(current)|  (MotionOptions::weights) plus the joint
//     centring term  lambda sum_j w_j (q_j - c_j)^2 / h_j  (MotionOptions::centring = lambda; c_j, h_j:
//     centre and half-width of joint j's range) is taken. The centring term costs nothing at the centre
//     and 2 lambda w_j per rad of further travel at a limit: where two configurations move about as
//     much (near the wrist singularity, where branches meet) the one nearer the middle of the ranges
//     wins, so that the wrist does not wind up towards a limit and then unwind by a full turn. The
//     motion limit below and RobotMove::cost are the motion alone.
//   * Motion threshold, push-back: a hypothesis whose least cost exceeds MotionOptions::motionLimit is
//     set aside and the next one popped, up to MotionOptions::candidates (K) hypotheses. The first one
//     within the limit is probed (a "push-back pick"); the ones set aside go back on the open list in
//     their original order, *beneath* the up-to-four hypotheses that the probe just taken adds (they
//     move deeper by the new hypotheses: the robot finishes the patch it is on before coming back).
//   * Convex-part rule (MotionOptions::convexRule, the paper's Section 3): a move is admissible as a
//     step only if it also needs no more motion along the current point's normal than the stand-off,
//     |(o' - o) . n| <= s (o, o': sensor origins, n: the surface normal at the current target, s: the
//     stand-off; convexRuleMotion()). On a convex part the motion is a descent, and the bound keeps o'
//     above the current point's tangent plane: o and o' both lie in that half-space, which holds no
//     part of a convex part, so the straight path between them cannot touch it. A move that fails the
//     rule is set aside like one over the limit.
//   * Only large motions left (K candidates, or the whole open list, all over the limit): the smallest is
//     taken and the robot travels through a safe retract point: tool pointing down (-z) above the centre
//     of the workspace box, MotionOptions::retractHeight above its top. If the safe point itself is out
//     of reach the transit goes direct (counted in transitsWithoutSafePoint).
//   * Revisits (MotionOptions::revisitTilt): a target the robot refused every pose for, or whose
//     shifted or tilted pose read nothing, is a miss: its no-data report says that the pose failed, not
//     that no surface is there (the tilted pose's beams may fall outside the sensor's window on a surface
//     the parent's normal did not predict). Misses are kept, and when the open list is empty they are
//     tried once more, nearest the sensor first, unless a discovered point has come within half a step
//     of one since: its normal is now the mean of the discovered normals within 2 steps (known from more
//     sides than its parent's), and it goes up the ladder in finer steps (0, revisitTilt, 2 revisitTilt,
//     ... up to tiltRings x refusedTilt, in twice the directions). The normals facing against the miss's
//     own are averaged apart (a sheet measured from both sides): the larger group's mean is tried first,
//     then, if no pose is admitted, the other's. As with the open list, the first of up
//     to K admitted within the motion limit is taken, else the one of least motion (a transit). Its
//     probe's neighbours go on the open list as any probe's do, and the scan goes on from there. A
//     revisited target is not kept again.
// Each loop iteration probes exactly one hypothesis (or consumes one unreachable or refused), so the
// planner's termination bound (probes <= workspace leaves, consuming rule) is kept (the targets from
// seen surface are popped like the planner's own, and each seen point is handed out at most once), with
// one probe more at most per miss: a revisit measures in a leaf already consumed, and is made once. IK
// runs at most K times per probe plus once per unreachable hypothesis (3 + tiltRings x tiltDirections
// times per refused target, 3 + revisit rings x directions per side per revisit).
//
// Scan time: every move is a synchronous joint move; each joint follows a trapezoidal velocity profile
// with its own speed and acceleration limit, and the move takes the longest joint time. Each probe adds
// MotionOptions::dwell (measurement settle time).
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "csfa/geometry/aabb.h"
#include "csfa/planner/planner.h"
#include "csfa/robot/collision_model.h"
#include "csfa/robot/robot.h"

namespace csfa {

JointVector ur10eSpeedLimits();  // rad/s: 120 deg/s for base and shoulder, 180 deg/s for the others

struct MotionOptions {
  JointVector weights = JointVector::Ones();  // w_j of the motion cost sum_j w_j |dq_j|; default 1 each
                                              // (plain joint-space L1, rad); >= 0, not all zero
  double motionLimit = std::numeric_limits<double>::infinity();  // push-back threshold on the cost, rad;
                                                                 // default none (inf); > 0 (a scan
                                                                 // resolves RobotSetup::motionLimit)
  double centring = 0.2;    // lambda of the joint-centring term lambda sum_j w_j (q_j - c_j)^2 / h_j, rad;
                            // default 0.2; >= 0 (0: least motion alone)
  bool convexRule = false;  // also require |(o' - o) . n| <= stand-off of a step (convex parts); default off
  std::size_t candidates = 8;    // K: hypotheses tried from the top of the open list before the
                                 // smallest motion is taken via the safe point; default 8; >= 1
  double retractHeight = 100.0;  // safe point height above the workspace box top, mm; default 100; >= 0
  JointVector speed = ur10eSpeedLimits();                 // per-joint speed limit, rad/s; > 0
  JointVector acceleration = JointVector::Constant(4.0);  // per-joint acceleration, rad/s^2; default 4; > 0
  double dwell = 0.05;             // time per measurement (settle + read), s; default 0.05; >= 0
  double standoffShift = 4.0;      // a pose the robot refuses is tried again at the stand-off + and - this,
                                   // mm; default 4 (the tri-laser's window is 30 +- 5 mm); [0, 10], 0 = off
  double refusedTilt = 20.0;       // then the sensor axis tilted by this about the target, deg; default 20;
                                   // [0, 45], 0 = off
  std::size_t tiltRings = 2;       // tilts tried: 1..rings x refusedTilt; default 2 (20 then 40 deg);
                                   // [1, 4], rings x refusedTilt <= 60 deg
  std::size_t tiltDirections = 4;  // directions per tilt, evenly round the normal; default 4; [1, 16]
  double revisitTilt = 10.0;       // misses (skipped targets, and targets whose shifted or tilted pose
                                   // read nothing) are revisited once when the open list is empty, their
                                   // normal the mean of the discovered normals within 2 steps, tilted by
                                   // 0, 1, 2, ... x this up to tiltRings x refusedTilt, in 2 x
                                   // tiltDirections directions (at most 16); deg; default 10; [0, 45],
                                   // 0 = no revisits
  std::size_t refusedSeen = 4;     // a skipped target hands the planner up to this many points the
                                   // robot's environmental sensing saw within 3 steps of it and the
                                   // scan has not discovered (Robot::seenSurface); default 4; [0, 64],
                                   // 0 = off
  JointVector home = (JointVector() << 0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966,
                      -1.5707963267948966, 0.0)
                         .finished();  // configuration the start pose's branch is chosen nearest to, rad
};
void validate(const MotionOptions& options);  // throws ParameterError naming the option

// Weighted joint motion between two configurations.
double motionCost(const JointVector& from, const JointVector& to, const JointVector& weights);
// The joint-centring term sum_j w_j (q_j - c_j)^2 / h_j for joint ranges [lower, upper] (c_j their
// centre, h_j their half-width), rad: 0 at the centre, w_j h_j at a limit.
double centringCost(const JointVector& q, const JointVector& weights, const JointVector& lower,
                    const JointVector& upper);
// The convex-part rule's motion: the signed displacement of the sensor origin from `from` to `to`
// along the surface normal at `from` (-from.axis), mm; negative is towards the surface's side.
double convexRuleMotion(const SensorPose& from, const SensorPose& to);
// The rule itself: |convexRuleMotion(from, to)| <= standoff.
bool convexRuleAdmits(const SensorPose& from, const SensorPose& to, double standoff);
// Whether some joint turns by more than pi going straight from `from` to `to` (an unwind).
bool unwinds(const JointVector& from, const JointVector& to);
// Unwinds along executed moves from `initial` (RobotScanReport::unwinds): a planned path's waypoints
// (MoveKind::Transit with no probe) count with the move they lead to, and a move counts when one
// joint's travel along it, waypoints included, exceeds pi. Without waypoints: the moves in which a joint
// turns by more than pi.
std::size_t countUnwinds(const JointVector& initial, std::span<const RobotMove> moves);
// Duration of one synchronous move with trapezoidal per-joint profiles, s.
double moveSeconds(const JointVector& from, const JointVector& to, const JointVector& speed,
                   const JointVector& acceleration);

struct RobotScanReport {
  std::vector<RobotMove> moves;              // in execution order
  std::vector<SensorPose> targets;           // tool poses visited by the robot, in probe order
  std::vector<Eigen::Vector3d> unreachable;  // hypothesis points with no configuration
  std::vector<Eigen::Vector3d> refused;      // hypothesis points skipped: the robot refused every pose
  std::size_t otherConfigurations = 0;       // probes taken at the configuration the robot answered
                                             // with instead of the least-motion one (Robot::admit)
  std::size_t shiftedStandoffs = 0;          // probes measured at the stand-off +- standoffShift
  std::size_t tiltedPoses = 0;               // probes measured with the axis tilted by refusedTilt
  std::size_t reachable = 0;                 // probes the robot executed
  std::size_t pushBacks = 0;                 // hypotheses set aside and reinserted
  std::size_t pushBackPicks = 0;             // probes of a hypothesis below the top of the open list
  std::size_t transits = 0;                  // moves through the safe point (or direct when unreachable)
  std::size_t transitsWithoutSafePoint = 0;  // transits that went direct: the safe point is out of reach
  std::size_t unwinds = 0;                   // moves in which a joint turns by more than pi (a joint
                                             // at its limit unwinding, or an IK branch change);
                                             // with avoidance, of the moves executed (countUnwinds)
  std::size_t convexRejections = 0;          // candidates set aside by the convex-part rule
  std::size_t revisits = 0;                  // misses tried again when the open list was empty (revisit())
  std::size_t hypothesisedBeyond = 0;        // targets put on the open list from seen surface near
                                             // skipped ones (MotionOptions::refusedSeen)
  bool startRefused = false;                 // the robot refused every pose at the start
  double motionLimit = 0.0;                  // the push-back threshold the scan ran with, rad (inf: none)
  bool startReachable = false;
  JointVector travel = JointVector::Zero();  // total |dq| per joint, rad
  double weightedTravel = 0.0;               // sum of move costs
  double motionSeconds = 0.0;                // sum of move durations, s
  double dwellSeconds = 0.0;                 // probes x dwell, s
  std::optional<ScanCollisions> truth;       // the moves checked against the true mesh (simulation only)
  std::optional<AvoidanceReport> avoidance;  // with --avoid-collisions (robot/transit_planner.h)
  double totalSeconds() const { return motionSeconds + dwellSeconds; }
};

// Section 3's policy between the planner and the robot, used by the drive loop (scan/drive.h).
class MotionPolicy {
 public:
  struct Pick {
    Hypothesis target;
    SensorPose pose;
    bool fallback = false;  // pose is a shifted or tilted one (the target's own was refused)
  };
  // `workspace` places the safe point and bounds the targets hypothesised beyond skipped ones; `standoff`
  // is the sensor's; `step` the planner's (the distance of those targets; 0: none are hypothesised).
  MotionPolicy(Robot& robot, const MotionOptions& motion, const Aabb& workspace, double standoff,
               double step = 0.0);
  // Moves to the start pose when it is reachable (from MotionOptions::home's branch) and the robot
  // admits it (else the stand-offs and tilts of a refused target); returns whether.
  bool start(const SensorPose& pose);
  // The pose the start took (the one given, or the shifted or tilted one the robot admitted).
  std::optional<SensorPose> startPose() const { return at_; }
  // The next target to measure, with the robot already moved there; unreachable targets on the way
  // are reported to the planner as no-data probes. Nothing when the planner has nothing left.
  std::optional<Pick> next(Planner& planner);
  // After the sensor measured `pick` (the planner already told): a fallback pose that read nothing is
  // kept to be revisited once the open list is empty (MotionOptions::revisitTilt).
  void measured(const Pick& pick, bool withData);
  // The motion time of every move the last next() made (to its pick), s.
  double lastPickSeconds() const { return pickSeconds_; }
  // Ends the scan: the report with the dwell time added.
  RobotScanReport finish();

 private:
  struct Candidate {
    Hypothesis h;
    SensorPose pose;
    JointVector q;
    double cost = 0.0;
    bool otherConfiguration = false;  // q is the robot's answer, not the least-motion configuration
    bool shifted = false;             // pose is at a shifted stand-off
    bool tilted = false;              // pose has the axis tilted by refusedTilt
  };
  struct Evaluation {
    std::optional<Candidate> candidate;  // nothing: out of reach, or refused by the robot
    bool refused = false;                // reachable, but the robot refused every stand-off tried
  };
  // The tilts a refused pose is tried at: ring k (1..rings) at k x tilt, `directions` round the normal.
  struct Ladder {
    double tilt = 0.0;  // deg; 0: no tilts
    std::size_t rings = 0, directions = 0;
    static Ladder of(const MotionOptions& m);         // refusedTilt, tiltRings, tiltDirections
    static Ladder revisitOf(const MotionOptions& m);  // revisitTilt steps up to the same largest tilt
  };
  Evaluation evaluate(const Hypothesis& h);
  Evaluation evaluate(const Hypothesis& h, const Ladder& ladder);
  // The least-motion configuration for `pose` as the robot admits it; nothing when out of reach or
  // refused (`reachable` says which).
  std::optional<Candidate> admitted(const Hypothesis& h, const SensorPose& pose, bool& reachable);
  bool admissible(const Candidate& c);
  // The neighbours of a skipped target (MotionOptions::refusedSteps), put back on the open list.
  void hypothesiseBeyond(Planner& planner, const Hypothesis& h);
  void move(const JointVector& to, MoveKind kind, std::int64_t probe);
  // Pops up to K candidates: the first within the limit, or nothing with `aside` holding the rest.
  std::optional<Candidate> popCandidates(Planner& planner, std::vector<Candidate>& aside);
  void transit(Candidate& pick);
  // A kept miss to measure again (MotionOptions::revisitTilt): nearest the sensor first, the first of
  // up to K the robot admits a pose of the revisit ladder for within the motion limit, else the one of
  // least motion among them. Misses reached since, or with no pose admitted, are dropped. Nothing when
  // none is left.
  std::optional<Candidate> revisit(const Planner& planner);
  // `h` with the mean normal of the discovered points within 2 steps that face its normal's way, and with
  // that of those that face against it (a sheet measured from both sides), the larger group first;
  // nothing when a discovered point lies within half a step (reached since) or none within 2 steps.
  std::vector<Hypothesis> refitted(const Planner& planner, const Hypothesis& h) const;

  Robot& robot_;
  MotionOptions m_;
  double standoff_;
  double step_;
  Aabb workspace_;
  Eigen::Vector3d safeOrigin_;
  std::optional<SensorPose> at_;  // the pose of the last target (or the start): the convex rule's "from"
  RobotScanReport report_;
  double pickSeconds_ = 0.0;        // lastPickSeconds()
  std::vector<Hypothesis> misses_;  // skipped targets and those whose fallback pose read nothing, to revisit
};

}  // namespace csfa
