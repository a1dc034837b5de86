#include "csfa/robot/transit_planner.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "csfa/error.h"
#include "robot/internal/advancement.h"

namespace csfa {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

constexpr double kRelErr = 0.1;  // the cloud distance is reported within 10 % (as the mesh's)
constexpr std::size_t kLeafSize = 8;

// A box tree over points (built once per sync that grows the tail past a quarter), leaves of <= 8.
struct PointTree {
  struct Node {
    Eigen::Vector3d lo, hi;
    std::size_t begin = 0, end = 0;  // range of `order` (leaves)
    int left = -1, right = -1;
  };
  std::vector<Node> nodes;
  std::vector<std::size_t> order;

  int build(const std::vector<Eigen::Vector3d>& pts, std::size_t begin, std::size_t end) {
    Node n;
    n.lo = n.hi = pts[order[begin]];
    for (std::size_t i = begin; i < end; ++i) {
      n.lo = n.lo.cwiseMin(pts[order[i]]);
      n.hi = n.hi.cwiseMax(pts[order[i]]);
    }
    n.begin = begin;
    n.end = end;
    const int id = static_cast<int>(nodes.size());
    nodes.push_back(n);
    if (end - begin <= kLeafSize) return id;
    int axis = 0;
    (n.hi - n.lo).maxCoeff(&axis);
    const std::size_t mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + static_cast<std::ptrdiff_t>(begin),
                     order.begin() + static_cast<std::ptrdiff_t>(mid),
                     order.begin() + static_cast<std::ptrdiff_t>(end), [&](std::size_t a, std::size_t b) {
                       return pts[a][axis] != pts[b][axis] ? pts[a][axis] < pts[b][axis] : a < b;
                     });
    const int l = build(pts, begin, mid), r = build(pts, mid, end);
    nodes[static_cast<std::size_t>(id)].left = l;
    nodes[static_cast<std::size_t>(id)].right = r;
    return id;
  }
  void rebuild(const std::vector<Eigen::Vector3d>& pts) {
    nodes.clear();
    order.resize(pts.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (!pts.empty()) build(pts, 0, pts.size());
  }
};

// The grown points as a BodyDistance: distances less the margin (so the 10 % bound holds for the grown
// distance itself).
class CloudDistance : public internal::BodyDistance {
 public:
  CloudDistance(const std::vector<Eigen::Vector3d>& pts, const PointTree& tree, std::size_t built,
                double margin, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi)
      : pts_(pts), tree_(tree), built_(built), margin_(margin), lo_(lo), hi_(hi) {}

  double distance(const Capsule& c) const override {
    Eigen::Vector3d blo, bhi;
    internal::bodyBox(c, blo, bhi);
    // The points not in the tree yet, one by one: a point at least `best` from the body's box is at
    // least that far from the body, so only the others need the exact distance.
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = built_; i < pts_.size(); ++i) {
      const Eigen::Vector3d& p = pts_[i];
      if (internal::boxDistance(p, p, blo, bhi) - margin_ >= best) continue;
      best = std::min(best, internal::pointBodyDistance(p, c) - margin_);
    }
    if (tree_.nodes.empty()) return std::max(best, 0.0);
    const auto bound = [&](int n) {
      const PointTree::Node& node = tree_.nodes[static_cast<std::size_t>(n)];
      return internal::boxBound(c, blo, bhi, node.lo, node.hi) - margin_;
    };
    return internal::nearestFirst(tree_.nodes, best, kRelErr, bound, [&](std::size_t i) {
      return internal::pointBodyDistance(pts_[tree_.order[i]], c) - margin_;
    });
  }
  double lowerBound(const Capsule& c) const override {
    if (pts_.empty()) return std::numeric_limits<double>::infinity();
    Eigen::Vector3d blo, bhi;
    internal::bodyBox(c, blo, bhi);
    return std::max(0.0, internal::boxDistance(blo, bhi, lo_, hi_) - margin_);
  }
  double relErr() const override { return kRelErr; }

 private:
  const std::vector<Eigen::Vector3d>& pts_;
  const PointTree& tree_;
  std::size_t built_;
  double margin_;
  Eigen::Vector3d lo_, hi_;
};

JointVector jointsOf(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  JointVector q;
  for (int j = 0; j < 6; ++j) q[j] = v->values[j];
  return q;
}

// Uniform samples in the space's bounds from a generator of our own (OMPL's RNG draws its seeds from one
// process-wide generator: two plans in one process would not repeat).
class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed) : ob::StateSampler(space), gen_(seed) {}
  void sampleUniform(ob::State* state) override {
    const ob::RealVectorBounds& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* v = state->as<ob::RealVectorStateSpace::StateType>();
    for (std::size_t j = 0; j < 6; ++j) v->values[j] = b.low[j] + (b.high[j] - b.low[j]) * unit();
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const ob::RealVectorBounds& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* v = state->as<ob::RealVectorStateSpace::StateType>();
    const auto* n = near->as<ob::RealVectorStateSpace::StateType>();
    for (std::size_t j = 0; j < 6; ++j)
      v->values[j] = std::clamp(n->values[j] + distance * (2.0 * unit() - 1.0), b.low[j], b.high[j]);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stdDev) override {
    sampleUniformNear(state, mean, stdDev);
  }

 private:
  double unit() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  std::mt19937_64 gen_;
};

class CloudMotionValidator : public ob::MotionValidator {
 public:
  CloudMotionValidator(const ob::SpaceInformationPtr& si,
                       std::function<bool(const JointVector&, const JointVector&)> clear)
      : ob::MotionValidator(si), clear_(std::move(clear)) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = clear_(jointsOf(s1), jointsOf(s2));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& lastValid) const override {
    if (checkMotion(s1, s2)) return true;
    if (lastValid.first) si_->copyState(lastValid.first, s1);
    lastValid.second = 0.0;
    return false;
  }

 private:
  std::function<bool(const JointVector&, const JointVector&)> clear_;
};

// Greedy shortening: from each kept configuration to the farthest later one in reach by a clear line.
std::vector<JointVector> shorten(const std::vector<JointVector>& path,
                                 const std::function<bool(const JointVector&, const JointVector&)>& clear) {
  std::vector<JointVector> out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !clear(path[i], path[j])) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void validate(const AvoidanceOptions& o) {
  if (!(o.margin >= 0.0 && o.margin <= 200.0))
    throw ParameterError("avoid_margin", "must be in [0, 200] mm, got " + formatNumber(o.margin));
  if (o.iterations < 1 || o.iterations > 1'000'000)
    throw ParameterError("plan_iterations", "must be in [1, 1e6]");
  if (!(o.range > 0.0 && o.range <= 6.3)) throw ParameterError("plan_range", "must be in (0, 6.3] rad");
  if (!(o.window > 0.0 && o.window <= 6.3)) throw ParameterError("plan_window", "must be in (0, 6.3] rad");
  if (o.frontierSteps > 10) throw ParameterError("avoid_frontier", "must be in [0, 10] steps");
  validate(o.camera);
}

struct PointObstacle::Impl {
  double margin = 0.0;
  std::vector<Eigen::Vector3d> points;
  PointTree tree;
  std::size_t built = 0;  // points[0, built) are in the tree, the rest are searched one by one
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  CloudDistance distance() const { return CloudDistance(points, tree, built, margin, lo, hi); }
};

PointObstacle::PointObstacle(double margin) : impl_(std::make_unique<Impl>()) {
  if (!(margin >= 0.0 && std::isfinite(margin))) throw ParameterError("avoid_margin", "must be >= 0 mm");
  impl_->margin = margin;
}
PointObstacle::PointObstacle(PointObstacle&&) noexcept = default;
PointObstacle& PointObstacle::operator=(PointObstacle&&) noexcept = default;
PointObstacle::~PointObstacle() = default;

void PointObstacle::add(std::span<const Eigen::Vector3d> points) {
  Impl& m = *impl_;
  if (points.empty()) return;
  if (m.points.empty()) m.lo = m.hi = points[0];
  for (const Eigen::Vector3d& p : points) {
    m.lo = m.lo.cwiseMin(p);
    m.hi = m.hi.cwiseMax(p);
  }
  m.points.insert(m.points.end(), points.begin(), points.end());
  if (m.points.size() - m.built > std::max<std::size_t>(32, m.built / 32)) {
    m.tree.rebuild(m.points);
    m.built = m.points.size();
  }
}

std::size_t PointObstacle::size() const { return impl_->points.size(); }

double PointObstacle::clearance(const Ur10e& robot, const JointVector& q, const ArmGeometry& g) const {
  return internal::culledClearance(armBodies(robot, q, g), g, impl_->distance());
}

MoveClearance PointObstacle::checkMove(const Ur10e& robot, const JointVector& from, const JointVector& to,
                                       const ArmGeometry& g) const {
  return internal::advanceMove(robot, from, to, g, impl_->distance(), false);
}

namespace {

// One RRT-Connect attempt in the ends' box grown by `window` per joint (within the limits), shortened.
TransitPlan attemptTransit(const Ur10e& robot, const JointVector& from, const JointVector& to,
                           const PointObstacle& obstacle, const ArmGeometry& g, const AvoidanceOptions& o,
                           std::uint64_t seed, const JointVector& window,
                           const std::function<bool(const JointVector&, const JointVector&)>& clearLine);

// The most any joint turns along `path`, rad.
double largestTravel(const std::vector<JointVector>& path) {
  JointVector travel = JointVector::Zero();
  for (std::size_t i = 1; i < path.size(); ++i) travel += (path[i] - path[i - 1]).cwiseAbs();
  return travel.maxCoeff();
}

}  // namespace

TransitPlan planTransit(const Ur10e& robot, const JointVector& from, const JointVector& to,
                        const PointObstacle& obstacle, const ArmGeometry& g, const AvoidanceOptions& o,
                        std::uint64_t seed) {
  TransitPlan out;
  const auto clearLine = [&](const JointVector& a, const JointVector& b) {
    return !obstacle.checkMove(robot, a, b, g).contact;
  };
  if (obstacle.clearance(robot, from, g) < g.contactTolerance ||
      obstacle.clearance(robot, to, g) < g.contactTolerance)
    return out;
  if (clearLine(from, to)) {
    out.planned = true;
    out.path = {from, to};
    out.rawWaypoints = 2;
    return out;
  }
  // The first attempt samples the ends' box grown by o.window per joint. When its path turns a joint
  // more than pi although no joint differs by that much between the ends (an unwind the move itself
  // does not need), a second attempt samples a box grown by at most half of what each joint has left
  // to pi, and its path is taken when it turns no joint further than the first one's does.
  const JointVector change = (to - from).cwiseAbs();
  TransitPlan first =
      attemptTransit(robot, from, to, obstacle, g, o, seed, JointVector::Constant(o.window), clearLine);
  if (!first.planned || change.maxCoeff() >= std::numbers::pi) return first;
  const double turned = largestTravel(first.path);
  if (turned <= std::numbers::pi) return first;
  const JointVector window =
      ((JointVector::Constant(std::numbers::pi) - change) / 2.0).cwiseMin(o.window).cwiseMax(0.0);
  TransitPlan narrow = attemptTransit(robot, from, to, obstacle, g, o, seed, window, clearLine);
  if (narrow.planned && largestTravel(narrow.path) <= turned) return narrow;
  return first;
}

namespace {

TransitPlan attemptTransit(const Ur10e& robot, const JointVector& from, const JointVector& to,
                           const PointObstacle& obstacle, const ArmGeometry& g, const AvoidanceOptions& o,
                           std::uint64_t seed, const JointVector& window,
                           const std::function<bool(const JointVector&, const JointVector&)>& clearLine) {
  TransitPlan out;
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  auto space = std::make_shared<ob::RealVectorStateSpace>(6);
  ob::RealVectorBounds bounds(6);
  const JointVector& lower = robot.options().lower;
  const JointVector& upper = robot.options().upper;
  for (int j = 0; j < 6; ++j) {
    const auto k = static_cast<unsigned>(j);
    bounds.setLow(k, std::max(lower[j], std::min(from[j], to[j]) - window[j]));
    bounds.setHigh(k, std::min(upper[j], std::max(from[j], to[j]) + window[j]));
  }
  space->setBounds(bounds);
  space->setStateSamplerAllocator([seed](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, seed);
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(
      [&](const ob::State* s) { return obstacle.clearance(robot, jointsOf(s), g) >= g.contactTolerance; });
  si->setMotionValidator(std::make_shared<CloudMotionValidator>(si, clearLine));
  si->setup();
  ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
  for (unsigned j = 0; j < 6; ++j) {
    start[j] = from[static_cast<int>(j)];
    goal[j] = to[static_cast<int>(j)];
  }
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal);
  og::RRTConnect rrt(si);
  rrt.setProblemDefinition(pdef);
  rrt.setRange(o.range);
  rrt.setNearestNeighbors<ompl::NearestNeighborsLinear>();  // exact, ties by insertion order
  rrt.setup();
  ob::IterationTerminationCondition iterations(static_cast<unsigned>(o.iterations));
  if (rrt.solve(iterations) != ob::PlannerStatus::EXACT_SOLUTION) return out;
  auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  std::vector<JointVector> raw;
  for (const ob::State* s : path->getStates()) raw.push_back(jointsOf(s));
  if (raw.size() < 2) return out;
  raw.front() = from;  // exactly the ends given
  raw.back() = to;
  out.rawWaypoints = raw.size();
  out.path = shorten(raw, clearLine);
  out.planned = true;
  return out;
}

}  // namespace

AvoidingRobot::AvoidingRobot(Robot& arm, const AvoidanceSetup& setup, const MotionOptions& motion,
                             std::function<const std::vector<Eigen::Vector3d>&()> discovered,
                             const Aabb& workspace)
    : arm_(arm),
      setup_(setup),
      motion_(motion),
      discovered_(std::move(discovered)),
      obstacle_(setup.options.margin),
      initial_(arm.configuration()) {
  validate(setup.options);
  validate(setup.geometry);
  const RangeCameraOptions& c = setup.options.camera;
  if (!setup.scene || (c.views == 0 && c.every == 0)) return;
  camera_.emplace(*setup.scene, c, setup.options.seed);
  if (workspace.empty()) return;
  for (const CameraView& v : cellViews(workspace, c.views, motion.retractHeight)) addView(v);
}

void AvoidingRobot::addView(const CameraView& v) {
  std::vector<Eigen::Vector3d> normals;
  const std::vector<Eigen::Vector3d> pts = camera_->view(v, &normals);
  obstacle_.add(pts);
  report_.cameraPoints += pts.size();
  seen_.insert(seen_.end(), pts.begin(), pts.end());
  seenNormals_.insert(seenNormals_.end(), normals.begin(), normals.end());
  seenUsed_.resize(seen_.size(), false);
}

std::vector<Robot::SeenPoint> AvoidingRobot::seenSurface(const Eigen::Vector3d& near, double radius,
                                                         double apart, std::size_t most) {
  std::vector<std::pair<double, std::size_t>> within;
  for (std::size_t i = 0; i < seen_.size(); ++i) {
    const double d = (seen_[i] - near).norm();
    if (!seenUsed_[i] && d <= radius) within.push_back({d, i});
  }
  std::sort(within.begin(), within.end());
  const std::vector<Eigen::Vector3d>& known = discovered_();
  std::vector<SeenPoint> out;
  for (const auto& [d, i] : within) {
    if (out.size() >= most) break;
    seenUsed_[i] = true;
    bool discovered = false;
    for (const Eigen::Vector3d& p : known) discovered = discovered || (p - seen_[i]).norm() <= apart;
    if (!discovered) out.push_back({seen_[i], seenNormals_[i]});
  }
  return out;
}

void AvoidingRobot::run(const JointVector& to, MoveKind kind, std::int64_t probe) {
  const JointVector q = arm_.configuration();
  const RobotMove mv{to, kind, motionCost(q, to, motion_.weights),
                     moveSeconds(q, to, motion_.speed, motion_.acceleration), probe};
  arm_.execute(mv);
  executed_.push_back(mv);
}

void AvoidingRobot::syncDiscovered() {
  const std::vector<Eigen::Vector3d>& pts = discovered_();
  if (pts.size() <= discoveredTaken_) return;
  obstacle_.add(std::span<const Eigen::Vector3d>(pts).subspan(discoveredTaken_));
  discoveredTaken_ = pts.size();
}

void AvoidingRobot::expect(std::span<const Hypothesis> pushed) {
  ++expected_;
  const std::size_t every = setup_.options.camera.every;
  if (camera_ && every > 0 && expected_ % every == 0) {
    // The wrist camera on the flange, looking along the tool axis from the measuring pose.
    const Ur10e& k = arm_.kinematics();
    const Eigen::Isometry3d tcp = k.toolPose(arm_.configuration());
    const Eigen::Vector3d axis = tcp.linear().col(2);
    const Eigen::Vector3d flange = tcp.translation() - k.options().tool.translation().norm() * axis;
    syncDiscovered();
    addView({flange, axis});
  }
  const std::size_t n = setup_.options.frontierSteps;
  if (n == 0 || pushed.empty()) return;
  const std::vector<Eigen::Vector3d>& pts = discovered_();
  guessed_.clear();
  for (const Hypothesis& h : pushed) {
    guessed_.push_back(h.point);
    if (h.parent < 0 || static_cast<std::size_t>(h.parent) >= pts.size()) continue;
    const Eigen::Vector3d& from = pts[static_cast<std::size_t>(h.parent)];
    for (std::size_t k = 2; k <= n; ++k) guessed_.push_back(from + static_cast<double>(k) * (h.point - from));
  }
  syncDiscovered();  // the discovered points first: the obstacle's order does not depend on when it syncs
  obstacle_.add(guessed_);
  report_.guessedPoints += guessed_.size();
}

std::optional<JointVector> AvoidingRobot::clearConfiguration(const JointVector& target) const {
  const Ur10e& k = arm_.kinematics();
  if (obstacle_.clearance(k, target, setup_.geometry) >= setup_.geometry.contactTolerance) return target;
  // The pose itself is reached inside the grown points: another IK branch of the same tool pose may not be.
  const JointVector q = arm_.configuration();
  const Eigen::Isometry3d tcp = k.toolPose(target);
  // Chosen as the motion policy chooses (motion plus the joint-centring term), so that a branch change
  // does not wind a joint up towards its limit.
  std::optional<JointVector> best;
  double bestCost = std::numeric_limits<double>::infinity();
  const JointVector& lo = k.options().lower;
  const JointVector& hi = k.options().upper;
  for (const JointVector& c : k.solveAxis(tcp.translation(), tcp.linear().col(2), q)) {
    const double cost =
        motionCost(q, c, motion_.weights) + motion_.centring * centringCost(c, motion_.weights, lo, hi);
    if (cost < bestCost && obstacle_.clearance(k, c, setup_.geometry) >= setup_.geometry.contactTolerance) {
      best = c;
      bestCost = cost;
    }
  }
  return best;
}

std::optional<JointVector> AvoidingRobot::admit(const JointVector& q) {
  syncDiscovered();
  std::optional<JointVector> c = clearConfiguration(q);
  if (!c && setup_.options.measureBlocked) return q;
  return c;
}

JointVector AvoidingRobot::clearBranch(const JointVector& target) {
  const std::optional<JointVector> c = clearConfiguration(target);
  if (!c) {
    ++report_.blockedTargets;
    return target;
  }
  if (*c != target) ++report_.branchChanges;
  return *c;
}

void AvoidingRobot::plannedOrStraight(const RobotMove& given) {
  const JointVector q = arm_.configuration();
  RobotMove move = given;
  move.q = clearBranch(given.q);
  ++report_.checkedMoves;
  if (!obstacle_.checkMove(arm_.kinematics(), q, move.q, setup_.geometry).contact) {
    run(move.q, move.kind, move.probe);
    return;
  }
  ++report_.blockedMoves;
  const std::uint64_t seed =
      setup_.options.seed + report_.plannedMoves + report_.plannedTransits + report_.planningFailures;
  const TransitPlan plan =
      planTransit(arm_.kinematics(), q, move.q, obstacle_, setup_.geometry, setup_.options, seed);
  if (!plan.planned) {
    ++report_.planningFailures;
    run(move.q, move.kind, move.probe);
    return;
  }
  ++report_.plannedMoves;
  for (std::size_t i = 1; i + 1 < plan.path.size(); ++i, ++report_.waypoints)
    run(plan.path[i], MoveKind::Transit, -1);
  run(move.q, move.kind, move.probe);
}

void AvoidingRobot::execute(const RobotMove& given) {
  const auto t0 = std::chrono::steady_clock::now();
  syncDiscovered();
  if (given.kind == MoveKind::Start) {
    arm_.execute(given);  // no motion counted, as the policy does
    executed_.push_back(given);
  } else if (given.kind == MoveKind::SafePoint) {
    pendingSafePoint_ = given;  // held back: the transit that follows decides whether it is needed
  } else if (given.kind == MoveKind::Transit && pendingSafePoint_) {
    RobotMove move = given;
    move.q = clearBranch(given.q);
    const RobotMove safe = *pendingSafePoint_;
    pendingSafePoint_.reset();
    ++report_.checkedMoves;
    const JointVector q = arm_.configuration();
    const std::uint64_t seed =
        setup_.options.seed + report_.plannedMoves + report_.plannedTransits + report_.planningFailures;
    const TransitPlan plan =
        planTransit(arm_.kinematics(), q, move.q, obstacle_, setup_.geometry, setup_.options, seed);
    if (plan.planned) {
      ++report_.plannedTransits;
      if (plan.path.size() > 2) ++report_.blockedMoves;
      for (std::size_t i = 1; i + 1 < plan.path.size(); ++i, ++report_.waypoints)
        run(plan.path[i], MoveKind::Transit, -1);
      run(move.q, move.kind, move.probe);
    } else {
      ++report_.planningFailures;
      ++report_.viaSafePoint;
      run(safe.q, MoveKind::SafePoint, -1);
      run(move.q, move.kind, move.probe);
    }
  } else {
    plannedOrStraight(given);
  }
  report_.planningSeconds += secondsSince(t0);
}

void AvoidingRobot::finish(RobotScanReport& report) {
  report.moves = executed_;
  report.travel.setZero();
  report.weightedTravel = 0.0;
  report.motionSeconds = 0.0;
  JointVector at = initial_;
  for (const RobotMove& mv : executed_) {
    if (mv.kind != MoveKind::Start) {
      report.travel += (mv.q - at).cwiseAbs();
      report.weightedTravel += mv.cost;
      report.motionSeconds += mv.seconds;
    }
    at = mv.q;
  }
  report.unwinds = countUnwinds(initial_, executed_);  // of the path executed, not the policy's moves
  report.avoidance = report_;
  report.avoidance->cameraViews = camera_ ? camera_->views() : 0;
  report.avoidance->seenTargets = report.hypothesisedBeyond;
  report.avoidance->revisitedTargets = report.revisits;
  report.avoidance->startRefused = report.startRefused;
  // The measuring poses the policy took from admit(): other IK branches, shifted stand-offs, skips.
  report.avoidance->branchChanges += report.otherConfigurations;
  report.avoidance->shiftedStandoffs = report.shiftedStandoffs;
  report.avoidance->tiltedPoses = report.tiltedPoses;
  report.avoidance->skippedTargets = report.refused.size();
}

}  // namespace csfa
