#include "csfa/robot/motion_policy.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "csfa/error.h"

namespace csfa {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The configuration among `sols` (non-empty) minimising motion from `from` plus the centring term
// (MotionOptions::centring), and its motion alone. One that no joint turns more than pi to reach is
// preferred to one that needs such a turn (an unwind), whatever their costs.
std::pair<JointVector, double> leastMotion(const std::vector<JointVector>& sols, const JointVector& from,
                                           const MotionOptions& m, const Ur10eOptions& limits) {
  std::size_t best = 0;
  bool bestUnwinds = true;
  double bestScore = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < sols.size(); ++i) {
    const double centring =
        m.centring > 0.0 ? m.centring * centringCost(sols[i], m.weights, limits.lower, limits.upper) : 0.0;
    const double score = motionCost(from, sols[i], m.weights) + centring;
    const bool turns = unwinds(from, sols[i]);
    // Strict: ties keep the first (IK branch order), deterministic.
    if ((!turns && bestUnwinds) || (turns == bestUnwinds && score < bestScore)) {
      bestScore = score;
      bestUnwinds = turns;
      best = i;
    }
  }
  return {sols[best], motionCost(from, sols[best], m.weights)};
}

bool positive(const JointVector& v) { return v.allFinite() && (v.array() > 0.0).all(); }

}  // namespace

JointVector ur10eSpeedLimits() {
  return (JointVector() << 120.0, 120.0, 180.0, 180.0, 180.0, 180.0).finished() * kDeg;
}

void validate(const MotionOptions& o) {
  if (!o.weights.allFinite() || (o.weights.array() < 0.0).any() || !(o.weights.sum() > 0.0))
    throw ParameterError("joint_weights", "must be finite, >= 0 and not all zero");
  if (!(o.motionLimit > 0.0)) throw ParameterError("motion_limit", "must be > 0 rad");
  if (!(o.centring >= 0.0) || !std::isfinite(o.centring))
    throw ParameterError("joint_centring", "must be finite and >= 0");
  if (o.candidates < 1) throw ParameterError("motion_candidates", "must be >= 1");
  if (!(o.retractHeight >= 0.0) || !std::isfinite(o.retractHeight))
    throw ParameterError("retract", "must be >= 0 mm");
  if (!positive(o.speed)) throw ParameterError("joint_speed", "must be > 0 rad/s");
  if (!positive(o.acceleration)) throw ParameterError("joint_acceleration", "must be > 0 rad/s^2");
  if (!(o.dwell >= 0.0) || !std::isfinite(o.dwell)) throw ParameterError("dwell", "must be >= 0 s");
  if (!(o.refusedTilt >= 0.0 && o.refusedTilt <= 45.0))
    throw ParameterError("refused_tilt", "must be in [0, 45] deg, got " + formatNumber(o.refusedTilt));
  if (o.refusedSeen > 64) throw ParameterError("refused_seen", "must be in [0, 64]");
  if (o.tiltRings < 1 || o.tiltRings > 4) throw ParameterError("tilt_rings", "must be in [1, 4]");
  if (!(static_cast<double>(o.tiltRings) * o.refusedTilt <= 60.0))
    throw ParameterError("tilt_rings", "times refused_tilt must be at most 60 deg");
  if (o.tiltDirections < 1 || o.tiltDirections > 16)
    throw ParameterError("tilt_directions", "must be in [1, 16]");
  if (!(o.revisitTilt >= 0.0 && o.revisitTilt <= 45.0))
    throw ParameterError("revisit_tilt", "must be in [0, 45] deg, got " + formatNumber(o.revisitTilt));
  if (!(o.standoffShift >= 0.0 && o.standoffShift <= 10.0))
    throw ParameterError("standoff_shift", "must be in [0, 10] mm, got " + formatNumber(o.standoffShift));
  if (!o.home.allFinite()) throw ParameterError("home", "must be finite");
}

double motionCost(const JointVector& from, const JointVector& to, const JointVector& weights) {
  return weights.dot((to - from).cwiseAbs());
}

double centringCost(const JointVector& q, const JointVector& weights, const JointVector& lower,
                    const JointVector& upper) {
  double u = 0.0;
  for (int j = 0; j < 6; ++j) {
    const double c = 0.5 * (lower[j] + upper[j]), h = 0.5 * (upper[j] - lower[j]);
    u += weights[j] * (q[j] - c) * (q[j] - c) / h;
  }
  return u;
}

double convexRuleMotion(const SensorPose& from, const SensorPose& to) {
  return (to.origin - from.origin).dot(-from.axis.normalized());
}

bool convexRuleAdmits(const SensorPose& from, const SensorPose& to, double standoff) {
  return std::abs(convexRuleMotion(from, to)) <= standoff;
}

bool unwinds(const JointVector& from, const JointVector& to) {
  return (to - from).cwiseAbs().maxCoeff() > std::numbers::pi;
}

std::size_t countUnwinds(const JointVector& initial, std::span<const RobotMove> moves) {
  std::size_t n = 0;
  JointVector at = initial, travel = JointVector::Zero();
  for (const RobotMove& mv : moves) {
    if (mv.kind != MoveKind::Start) travel += (mv.q - at).cwiseAbs();
    at = mv.q;
    if (mv.kind == MoveKind::Transit && mv.probe < 0) continue;  // a waypoint: the move goes on
    if (travel.maxCoeff() > std::numbers::pi) ++n;
    travel.setZero();
  }
  return n;
}

double moveSeconds(const JointVector& from, const JointVector& to, const JointVector& speed,
                   const JointVector& acceleration) {
  double t = 0.0;
  for (int j = 0; j < 6; ++j) {
    const double d = std::abs(to[j] - from[j]), v = speed[j], a = acceleration[j];
    // Trapezoid when the joint reaches its speed limit (d >= v^2 / a), triangle otherwise.
    const double tj = d >= v * v / a ? d / v + v / a : 2.0 * std::sqrt(d / a);
    t = std::max(t, tj);
  }
  return t;
}

std::string toString(MoveKind kind) {
  switch (kind) {
    case MoveKind::Start:
      return "start";
    case MoveKind::Step:
      return "step";
    case MoveKind::PushBackPick:
      return "push_back_pick";
    case MoveKind::SafePoint:
      return "safe_point";
    case MoveKind::Transit:
      return "transit";
  }
  return "?";
}

MotionPolicy::MotionPolicy(Robot& robot, const MotionOptions& motion, const Aabb& workspace, double standoff,
                           double step)
    : robot_(robot), m_(motion), standoff_(standoff), step_(step), workspace_(workspace) {
  validate(motion);
  const Eigen::Vector3d c = 0.5 * (workspace.min + workspace.max);
  safeOrigin_ = Eigen::Vector3d(c.x(), c.y(), workspace.max.z() + motion.retractHeight);
}

bool MotionPolicy::start(const SensorPose& pose) {
  const std::vector<JointVector> sols = robot_.kinematics().solveAxis(pose.origin, pose.axis, m_.home);
  report_.startReachable = !sols.empty();
  if (!report_.startReachable) return false;
  const JointVector q = leastMotion(sols, m_.home, m_, robot_.kinematics().options()).first;
  std::optional<JointVector> taken = robot_.admit(q);
  SensorPose at = pose;
  if (!taken) {
    // Refused where the operator put it: the stand-offs and tilts of any refused target, from home.
    const Hypothesis h{pose.origin + standoff_ * pose.axis.normalized(), -pose.axis.normalized(), -1};
    const Evaluation e = evaluate(h);
    if (!e.candidate) {
      report_.startReachable = false;  // no pose there clear of what the arm knows: not taken
      report_.startRefused = true;
      return false;
    }
    taken = e.candidate->q;
    at = e.candidate->pose;
  }
  const RobotMove first{*taken, MoveKind::Start, 0.0, 0.0, -1};
  robot_.execute(first);
  report_.moves.push_back(first);
  at_ = at;
  return true;
}

void MotionPolicy::move(const JointVector& to, MoveKind kind, std::int64_t probe) {
  const JointVector q = robot_.configuration();
  const RobotMove mv{to, kind, motionCost(q, to, m_.weights), moveSeconds(q, to, m_.speed, m_.acceleration),
                     probe};
  report_.travel += (to - q).cwiseAbs();
  if (unwinds(q, to)) ++report_.unwinds;
  report_.weightedTravel += mv.cost;
  report_.motionSeconds += mv.seconds;
  pickSeconds_ += mv.seconds;
  robot_.execute(mv);
  report_.moves.push_back(mv);
}

std::optional<MotionPolicy::Candidate> MotionPolicy::admitted(const Hypothesis& h, const SensorPose& pose,
                                                              bool& reachable) {
  const JointVector q = robot_.configuration();
  const std::vector<JointVector> sols = robot_.kinematics().solveAxis(pose.origin, pose.axis, q);
  reachable = !sols.empty();
  if (!reachable) return std::nullopt;
  const auto [best, cost] = leastMotion(sols, q, m_, robot_.kinematics().options());
  const std::optional<JointVector> taken = robot_.admit(best);
  if (!taken) return std::nullopt;
  if (*taken == best) return Candidate{h, pose, best, cost};
  return Candidate{h, pose, *taken, motionCost(q, *taken, m_.weights), true};
}

MotionPolicy::Ladder MotionPolicy::Ladder::of(const MotionOptions& m) {
  return {m.refusedTilt, m.tiltRings, m.tiltDirections};
}

MotionPolicy::Ladder MotionPolicy::Ladder::revisitOf(const MotionOptions& m) {
  // Up to the same largest tilt in finer steps, twice as many directions.
  if (!(m.revisitTilt > 0.0)) return {};
  const double largest = m.refusedTilt * static_cast<double>(m.tiltRings);
  const auto rings = static_cast<std::size_t>(std::floor(largest / m.revisitTilt + 1e-9));
  return {rings > 0 ? m.revisitTilt : 0.0, rings, std::min<std::size_t>(16, 2 * m.tiltDirections)};
}

MotionPolicy::Evaluation MotionPolicy::evaluate(const Hypothesis& h) { return evaluate(h, Ladder::of(m_)); }

MotionPolicy::Evaluation MotionPolicy::evaluate(const Hypothesis& h, const Ladder& ladder) {
  // The ladder below is walked in order and its first admitted pose is taken, except one that the
  // robot admitted only on another IK branch a joint would turn by more than pi to reach (an unwind):
  // that one is kept in case no later pose needs none.
  const JointVector at = robot_.configuration();
  std::optional<Candidate> unwinding;
  const auto take = [&](std::optional<Candidate>& c) {
    if (c && c->otherConfiguration && unwinds(at, c->q)) {
      if (!unwinding) unwinding = std::move(c);
      return false;
    }
    return c.has_value();
  };
  bool reachable = false;
  if (std::optional<Candidate> c = admitted(h, poseFor(h, standoff_), reachable); take(c))
    return {std::move(c)};
  if (!reachable) return {};
  // Refused at the stand-off: the same axis a little farther, then a little nearer.
  if (m_.standoffShift > 0.0) {
    for (const double s : {standoff_ + m_.standoffShift, standoff_ - m_.standoffShift}) {
      bool shiftedReachable = false;
      std::optional<Candidate> c = admitted(h, poseFor(h, s), shiftedReachable);
      if (c) c->shifted = true;
      if (take(c)) return {std::move(c)};
    }
  }
  // Then the axis tilted about the target point (it still passes through it): ring k at k x the tilt,
  // towards the tilt directions evenly round the normal.
  if (ladder.tilt > 0.0) {
    const Eigen::Vector3d n = h.normal.normalized(), u = n.unitOrthogonal(), v = n.cross(u);
    for (std::size_t k = 1; k <= ladder.rings; ++k) {
      const double a = static_cast<double>(k) * ladder.tilt * kDeg;
      for (std::size_t i = 0; i < ladder.directions; ++i) {
        const double b =
            2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(ladder.directions);
        // Four directions are u, v, -u, -v exactly (as before the directions were a parameter).
        const Eigen::Vector3d t = ladder.directions == 4 ? (i == 0   ? u
                                                            : i == 1 ? v
                                                            : i == 2 ? Eigen::Vector3d(-u)
                                                                     : Eigen::Vector3d(-v))
                                                         : Eigen::Vector3d(std::cos(b) * u + std::sin(b) * v);
        Hypothesis tilted = h;
        tilted.normal = std::cos(a) * n + std::sin(a) * t;
        bool tiltedReachable = false;
        std::optional<Candidate> c = admitted(h, poseFor(tilted, standoff_), tiltedReachable);
        if (c) c->tilted = true;
        if (take(c)) return {std::move(c)};
      }
    }
  }
  if (unwinding) return {std::move(unwinding)};
  return {std::nullopt, true};
}

void MotionPolicy::hypothesiseBeyond(Planner& planner, const Hypothesis& h) {
  if (m_.refusedSeen == 0 || !(step_ > 0.0)) return;
  std::vector<Hypothesis> out;
  for (const Robot::SeenPoint& p : robot_.seenSurface(h.point, 3.0 * step_, step_, m_.refusedSeen))
    if (workspace_.contains(p.point)) out.push_back({p.point, p.normal, -1});
  report_.hypothesisedBeyond += out.size();
  planner.putBack(out);
}

bool MotionPolicy::admissible(const Candidate& c) {
  if (c.cost > m_.motionLimit) return false;
  if (m_.convexRule && at_ && !convexRuleAdmits(*at_, c.pose, standoff_)) {
    ++report_.convexRejections;
    return false;
  }
  return true;
}

std::optional<MotionPolicy::Candidate> MotionPolicy::popCandidates(Planner& planner,
                                                                   std::vector<Candidate>& aside) {
  while (aside.size() < m_.candidates) {
    const std::optional<Hypothesis> h = planner.next();
    if (!h) break;
    Evaluation e = evaluate(*h);
    if (!e.candidate) {
      // Out of reach or refused: a probe with no data for the planner (it hypothesises nothing from here).
      (e.refused ? report_.refused : report_.unreachable).push_back(h->point);
      planner.report(*h, poseFor(*h, standoff_), std::nullopt);
      if (e.refused) {
        hypothesiseBeyond(planner, *h);
        if (m_.revisitTilt > 0.0) misses_.push_back(*h);
      }
      continue;
    }
    std::optional<Candidate>& c = e.candidate;
    if (admissible(*c)) return c;
    aside.push_back(std::move(*c));
  }
  return std::nullopt;
}

void MotionPolicy::transit(Candidate& pick) {
  ++report_.transits;
  const JointVector q = robot_.configuration();
  const std::vector<JointVector> safe =
      robot_.kinematics().solveAxis(safeOrigin_, -Eigen::Vector3d::UnitZ(), q);
  if (safe.empty()) {
    ++report_.transitsWithoutSafePoint;
    return;
  }
  move(leastMotion(safe, q, m_, robot_.kinematics().options()).first, MoveKind::SafePoint, -1);
  // From the safe point the least-motion configuration of the target may differ (the pose the robot
  // admitted stays: a refusal here would leave the move to the safe point without a target).
  bool reachable = false;
  if (std::optional<Candidate> c = admitted(pick.h, pick.pose, reachable)) {
    c->shifted = pick.shifted;
    c->tilted = pick.tilted;
    pick = *c;
  }
}

std::optional<MotionPolicy::Pick> MotionPolicy::next(Planner& planner) {
  pickSeconds_ = 0.0;
  std::vector<Candidate> aside;
  std::optional<Candidate> pick = popCandidates(planner, aside);
  const auto hypotheses = [](const std::vector<Candidate>& cs) {
    std::vector<Hypothesis> hs;
    for (const Candidate& c : cs) hs.push_back(c.h);
    return hs;
  };
  if (!pick && planner.result().budgetExhausted) {
    planner.putBack(hypotheses(aside));
    return std::nullopt;
  }
  MoveKind kind = MoveKind::Step;
  bool revisiting = false;  // a revisit is measured once: its miss is not kept again
  if (pick) {
    if (!aside.empty()) kind = MoveKind::PushBackPick;
  } else if (aside.empty()) {
    pick = revisit(planner);
    if (!pick) return std::nullopt;  // open list exhausted, nothing to revisit
    kind = pick->cost > m_.motionLimit ? MoveKind::Transit : MoveKind::Step;
    revisiting = true;
  } else {
    const auto smallest = std::min_element(
        aside.begin(), aside.end(), [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
    pick = *smallest;
    aside.erase(smallest);
    kind = MoveKind::Transit;
  }
  // Push back: the ones set aside return in their original order (the first popped on top), below
  // whatever the probe of the pick adds.
  planner.putBack(hypotheses(aside));
  report_.pushBacks += aside.size();

  const auto probe = static_cast<std::int64_t>(planner.result().probeCount());
  if (kind == MoveKind::Transit) transit(*pick);
  if (kind == MoveKind::PushBackPick) ++report_.pushBackPicks;
  if (pick->otherConfiguration) ++report_.otherConfigurations;
  if (pick->shifted) ++report_.shiftedStandoffs;
  if (pick->tilted) ++report_.tiltedPoses;
  move(pick->q, kind, probe);
  report_.targets.push_back(pick->pose);
  at_ = pick->pose;
  ++report_.reachable;
  return Pick{pick->h, pick->pose, !revisiting && (pick->shifted || pick->tilted)};
}

void MotionPolicy::measured(const Pick& pick, bool withData) {
  if (!withData && pick.fallback && m_.revisitTilt > 0.0) misses_.push_back(pick.target);
}

std::vector<Hypothesis> MotionPolicy::refitted(const Planner& planner, const Hypothesis& h) const {
  // The discovered normals within 2 steps, in two groups: those facing the target's own normal's way and
  // those facing against it (a sheet measured from both sides). Each group's mean is a normal to try,
  // the group with more points first.
  const std::vector<Eigen::Vector3d>& points = planner.result().points;
  const std::vector<Eigen::Vector3d>& normals = planner.result().normals;
  Eigen::Vector3d sum[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::size_t count[2] = {0, 0};
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d = (points[i] - h.point).norm();
    if (d <= 0.5 * step_) return {};  // reached since
    if (d > 2.0 * step_) continue;
    const int side = normals[i].dot(h.normal) >= 0.0 ? 0 : 1;
    sum[side] += normals[i];
    ++count[side];
  }
  std::vector<Hypothesis> out;
  const int first = count[1] > count[0] ? 1 : 0;
  for (const int side : {first, 1 - first}) {
    if (count[side] == 0 || !(sum[side].norm() > 1e-9)) continue;
    Hypothesis r = h;
    r.normal = sum[side].normalized();
    r.parent = -1;
    out.push_back(r);
  }
  return out;
}

std::optional<MotionPolicy::Candidate> MotionPolicy::revisit(const Planner& planner) {
  // Nearest the sensor first; as with the open list, the first of up to K admitted within the motion
  // limit is taken, else the one of least motion among them (through a transit).
  const Eigen::Vector3d from = at_ ? Eigen::Vector3d(at_->origin) : safeOrigin_;
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t i = 0; i < misses_.size(); ++i)
    order.push_back({(misses_[i].point - from).squaredNorm(), i});
  std::sort(order.begin(), order.end());
  std::vector<bool> done(misses_.size(), false);
  std::optional<Candidate> pick;
  std::size_t pickIndex = 0, admitted = 0;
  for (const auto& [d2, i] : order) {
    const std::vector<Hypothesis> refits = refitted(planner, misses_[i]);
    if (refits.empty()) {
      done[i] = true;
      continue;
    }
    Evaluation e;
    for (const Hypothesis& h : refits)
      if ((e = evaluate(h, Ladder::revisitOf(m_))).candidate) break;
    if (!e.candidate) {  // no pose for it even so: given up
      done[i] = true;
      ++report_.revisits;
      continue;
    }
    if (!pick || e.candidate->cost < pick->cost) {
      pick = std::move(e.candidate);
      pickIndex = i;
    }
    if (pick->cost <= m_.motionLimit || ++admitted >= m_.candidates) break;
  }
  if (pick) {
    done[pickIndex] = true;
    ++report_.revisits;
  }
  std::vector<Hypothesis> kept;
  for (std::size_t i = 0; i < misses_.size(); ++i)
    if (!done[i]) kept.push_back(misses_[i]);
  misses_ = std::move(kept);
  return pick;
}

RobotScanReport MotionPolicy::finish() {
  report_.dwellSeconds = static_cast<double>(report_.reachable) * m_.dwell;
  report_.motionLimit = m_.motionLimit;
  return std::move(report_);
}

}  // namespace csfa
