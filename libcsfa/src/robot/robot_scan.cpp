#include "csfa/robot/robot_scan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>

#include "csfa/error.h"
#include "csfa/io/scan_files.h"
#include "csfa/mesh/sample.h"
#include "csfa/metrics/coverage.h"
#include "csfa/scan/simulated_scan.h"

namespace csfa {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Candidate {
  Hypothesis h;
  SensorPose pose;
  JointVector q;
  double cost = 0.0;
};

// The least-cost configuration among `sols` from `from`; sols must be non-empty.
std::pair<JointVector, double> leastMotion(const std::vector<JointVector>& sols, const JointVector& from,
                                           const JointVector& weights) {
  std::size_t best = 0;
  double bestCost = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < sols.size(); ++i) {
    const double c = motionCost(from, sols[i], weights);
    if (c < bestCost) {  // strict: ties keep the first (IK branch order), deterministic
      bestCost = c;
      best = i;
    }
  }
  return {sols[best], bestCost};
}

class Driver {
 public:
  Driver(Sensor& sensor, const Ur10e& robot, const MotionOptions& motion, const Aabb& workspace)
      : sensor_(sensor), robot_(robot), m_(motion) {
    const Eigen::Vector3d c = 0.5 * (workspace.min + workspace.max);
    safeOrigin_ = Eigen::Vector3d(c.x(), c.y(), workspace.max.z() + motion.retractHeight);
  }

  void move(const JointVector& to, MoveKind kind, std::int64_t probe) {
    RobotMove mv{to, kind, motionCost(q_, to, m_.weights), moveSeconds(q_, to, m_.speed, m_.acceleration),
                 probe};
    report_.travel += (to - q_).cwiseAbs();
    if ((to - q_).cwiseAbs().maxCoeff() > std::numbers::pi) ++report_.unwinds;
    report_.weightedTravel += mv.cost;
    report_.motionSeconds += mv.seconds;
    report_.moves.push_back(mv);
    q_ = to;
  }

  std::optional<Candidate> evaluate(const Hypothesis& h) const {
    const SensorPose pose = CsfaPlanner::poseFor(h, sensor_.standoff());
    const std::vector<JointVector> sols = robot_.solveAxis(pose.origin, pose.axis, q_);
    if (sols.empty()) return std::nullopt;
    const auto [q, cost] = leastMotion(sols, q_, m_.weights);
    return Candidate{h, pose, q, cost};
  }

  RobotScanResult run(const Hypothesis& start, const CsfaOptions& options, const ProgressCallback& progress,
                      std::size_t progressEvery) {
    q_ = m_.home;
    // Algorithm 2, lines 3-5: the operator puts the sensor on the surface at the start; its reading
    // (P1, N1) is the first hypothesis. An unreachable start leaves the operator's placement on the
    // open list, where it is recorded as unreachable like any other target.
    Hypothesis first = start;
    {
      const SensorPose pose = CsfaPlanner::poseFor(start, sensor_.standoff());
      const std::vector<JointVector> sols = robot_.solveAxis(pose.origin, pose.axis, m_.home);
      report_.startReachable = !sols.empty();
      if (report_.startReachable) {
        const auto reading = sensor_.measure(pose);
        if (!reading)
          throw InputError(
              "the sensor sees no surface at the start point (is --start on the part and "
              "--start-normal on the scanned side?)");
        first = {reading->point, reading->normal, -1};
        q_ = leastMotion(sols, m_.home, m_.weights).first;
        report_.moves.push_back({q_, MoveKind::Start, 0.0, 0.0, -1});
      }
    }
    CsfaPlanner planner(options, first);

    std::size_t count = 0;
    std::vector<Candidate> aside;
    for (;;) {
      aside.clear();
      std::optional<Candidate> pick;
      while (aside.size() < m_.candidates) {
        const std::optional<Hypothesis> h = planner.next();
        if (!h) break;
        std::optional<Candidate> c = evaluate(*h);
        if (!c) {
          // Out of reach: a probe with no data for the planner (it hypothesises nothing from here).
          report_.unreachable.push_back(h->point);
          planner.report(*h, CsfaPlanner::poseFor(*h, sensor_.standoff()), std::nullopt);
          continue;
        }
        if (c->cost <= m_.motionLimit) {
          pick = std::move(c);
          break;
        }
        aside.push_back(std::move(*c));
      }
      if (!pick && planner.result().budgetExhausted) {
        for (auto it = aside.rbegin(); it != aside.rend(); ++it) planner.openList().push_back(it->h);
        break;
      }
      MoveKind kind = MoveKind::Step;
      if (pick) {
        if (!aside.empty()) kind = MoveKind::PushBackPick;
      } else {
        if (aside.empty()) break;  // open list exhausted
        const auto smallest =
            std::min_element(aside.begin(), aside.end(),
                             [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
        pick = *smallest;
        aside.erase(smallest);
        kind = MoveKind::Transit;
      }
      // Push back: the ones set aside return in their original order (the first popped on top), below
      // whatever the probe below adds.
      std::vector<Hypothesis>& open = planner.openList();
      for (auto it = aside.rbegin(); it != aside.rend(); ++it) open.push_back(it->h);
      report_.pushBacks += aside.size();

      const auto probe = static_cast<std::int64_t>(planner.result().probes.size());
      if (kind == MoveKind::Transit) {
        ++report_.transits;
        const std::vector<JointVector> safe = robot_.solveAxis(safeOrigin_, -Eigen::Vector3d::UnitZ(), q_);
        if (safe.empty()) {
          ++report_.transitsWithoutSafePoint;
        } else {
          move(leastMotion(safe, q_, m_.weights).first, MoveKind::SafePoint, -1);
          // From the safe point the least-motion configuration of the target may differ.
          pick = evaluate(pick->h).value_or(*pick);
        }
      } else if (kind == MoveKind::PushBackPick) {
        ++report_.pushBackPicks;
      }
      move(pick->q, kind, probe);
      report_.targets.push_back(pick->pose);
      ++report_.reachable;
      planner.report(pick->h, pick->pose, sensor_.measure(pick->pose));
      if (progress && ++count % progressEvery == 0)
        progress({planner.result().probes.size(), planner.result().points.size(), planner.openList().size()});
    }
    report_.dwellSeconds = static_cast<double>(report_.reachable) * m_.dwell;
    return {planner.takeResult(), std::move(report_)};
  }

 private:
  Sensor& sensor_;
  const Ur10e& robot_;
  const MotionOptions& m_;
  Eigen::Vector3d safeOrigin_;
  JointVector q_ = JointVector::Zero();
  RobotScanReport report_;
};

bool positive(const JointVector& v) { return v.allFinite() && (v.array() > 0.0).all(); }

std::string formatRow(const JointVector& q) {
  std::string s;
  char buf[32];
  for (int j = 0; j < 6; ++j) {
    std::snprintf(buf, sizeof buf, ",%.9f", q[j] + 0.0);  // + 0.0: no "-0"
    s += buf;
  }
  return s;
}

}  // namespace

JointVector ur10eSpeedLimits() {
  return (JointVector() << 120.0, 120.0, 180.0, 180.0, 180.0, 180.0).finished() * kDeg;
}

void validate(const MotionOptions& o) {
  if (!o.weights.allFinite() || (o.weights.array() < 0.0).any() || !(o.weights.sum() > 0.0))
    throw ParameterError("--joint-weights must be finite, >= 0 and not all zero");
  if (!(o.motionLimit > 0.0)) throw ParameterError("--motion-limit must be > 0 rad");
  if (o.candidates < 1) throw ParameterError("motion candidates K must be >= 1");
  if (!(o.retractHeight >= 0.0) || !std::isfinite(o.retractHeight))
    throw ParameterError("retract height must be >= 0 mm");
  if (!positive(o.speed)) throw ParameterError("joint speed limits must be > 0 rad/s");
  if (!positive(o.acceleration)) throw ParameterError("--joint-acceleration must be > 0 rad/s^2");
  if (!(o.dwell >= 0.0) || !std::isfinite(o.dwell)) throw ParameterError("--dwell must be >= 0 s");
  if (!o.home.allFinite()) throw ParameterError("home configuration must be finite");
}

double motionCost(const JointVector& from, const JointVector& to, const JointVector& weights) {
  return weights.dot((to - from).cwiseAbs());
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

RobotScanResult runRobotCsfa(Sensor& sensor, const Hypothesis& start, const CsfaOptions& options,
                             const Ur10e& robot, const MotionOptions& motion,
                             const ProgressCallback& progress, std::size_t progressEvery) {
  validate(motion);
  validate(options);
  Driver driver(sensor, robot, motion, options.workspace);
  return driver.run(start, options, progress, progressEvery == 0 ? 1 : progressEvery);
}

RobotSimulatedScan simulateRobotScan(const TriangleMesh& mesh, const SimulatedScanOptions& options,
                                     const Ur10eOptions& robotOptions, const MotionOptions& motion,
                                     SimulatedScan& out) {
  validate(motion);
  const Ur10e robot(robotOptions);
  RobotSimulatedScan result;
  SimulatedScanOptions o = options;
  o.driver = [&](Sensor& sensor, const Hypothesis& start, const CsfaOptions& planner,
                 const ProgressCallback& progress) {
    RobotScanResult r = runRobotCsfa(sensor, start, planner, robot, motion, progress);
    result.robot = std::move(r.robot);
    return std::move(r.scan);
  };
  out = simulateScan(mesh, o);
  if (options.evaluate && !result.robot.unreachable.empty()) {
    // The ground truth the coverage was measured on (same count and seed), each uncovered sample
    // attributed to the nearest probe target.
    const SurfaceSamples truth = sampleSurface(mesh, {out.coverage.samples, options.coverage.seed});
    std::vector<Eigen::Vector3d> reached;
    for (const RobotMove& m : result.robot.moves)
      if (m.probe >= 0) reached.push_back(out.scan.probes[static_cast<std::size_t>(m.probe)].target);
    const std::vector<double> found = nearestDistances(out.scan.points, truth.points);
    const std::vector<double> toUnreachable = nearestDistances(result.robot.unreachable, truth.points);
    const std::vector<double> toReached = nearestDistances(reached, truth.points);
    std::size_t lost = 0;
    for (std::size_t i = 0; i < truth.points.size(); ++i)
      if (found[i] > options.step && toUnreachable[i] < toReached[i]) ++lost;
    result.unreachableSamples = lost;
    result.unreachableArea =
        out.coverage.area * static_cast<double>(lost) / static_cast<double>(truth.points.size());
  }
  return result;
}

void writeJointsCsv(const std::filesystem::path& path, const RobotScanReport& report) {
  std::ostringstream s;
  s << "index,kind,probe,q1,q2,q3,q4,q5,q6,cost,seconds\n";
  char buf[64];
  for (std::size_t i = 0; i < report.moves.size(); ++i) {
    const RobotMove& m = report.moves[i];
    s << i << ',' << toString(m.kind) << ',' << m.probe << formatRow(m.q);
    std::snprintf(buf, sizeof buf, ",%.9f,%.9f\n", m.cost, m.seconds);
    s << buf;
  }
  writeText(path, s.str());
}

void writeRoboDkCsv(const std::filesystem::path& path, const RobotScanReport& report) {
  std::ostringstream s;
  char buf[160];
  for (const SensorPose& p : report.targets) {
    std::snprintf(buf, sizeof buf, "%.6f,%.6f,%.6f,%.9f,%.9f,%.9f\n", p.origin.x() + 0.0, p.origin.y() + 0.0,
                  p.origin.z() + 0.0, p.axis.x() + 0.0, p.axis.y() + 0.0, p.axis.z() + 0.0);
    s << buf;
  }
  writeText(path, s.str());
}

namespace {
std::vector<double> parseNumbers(const std::string& text, const std::string& option,
                                 const std::string& expected) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw ParameterError(option + ": '" + item + "' is not a number (expected " + expected + ")");
    }
    if (!std::isfinite(v.back())) throw ParameterError(option + ": values must be finite");
  }
  return v;
}
}  // namespace

JointVector parseJointVector(const std::string& text, const std::string& option) {
  const std::vector<double> v = parseNumbers(text, option, "Q1,...,Q6");
  if (v.size() != 6) throw ParameterError(option + ": expected six comma-separated numbers");
  return Eigen::Map<const JointVector>(v.data());
}

Eigen::Isometry3d parsePose(const std::string& text, const std::string& option) {
  const std::vector<double> v = parseNumbers(text, option, "X,Y,Z[,RX,RY,RZ]");
  if (v.size() != 3 && v.size() != 6) throw ParameterError(option + ": expected X,Y,Z[,RX,RY,RZ]");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  if (v.size() == 6) {
    const Eigen::Vector3d r(v[3], v[4], v[5]);
    if (r.norm() > 0.0) pose.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  }
  return pose;
}

}  // namespace csfa
