#include "csfa/scan/drive.h"

#include "csfa/error.h"

namespace csfa {

namespace {

Hypothesis firstTarget(Sensor& sensor, const SensorPose& start) {
  const std::optional<Measurement> first = sensor.measure(start);
  if (!first)
    throw ParameterError(
        "start",
        "the sensor sees no surface at the start placement (is the start on the part, and the "
        "start normal on the scanned side?)");
  return {first->point, first->normal, -1};
}

bool cancelled(const DriveOptions& o) { return o.cancel && o.cancel->load(std::memory_order_relaxed); }

// The positions the last reading took beyond `pose` (DriveResult::sensorMoves).
void countVisits(const Sensor& sensor, const SensorPose& pose, DriveResult& out) {
  const std::vector<SensorPose> visited = sensor.lastVisitedPoses();
  if (visited.size() <= 1) return;
  out.sensorMoves += visited.size() - 1;
  Eigen::Vector3d at = pose.origin;
  for (const SensorPose& v : visited) {
    out.sensorMovesLength += (v.origin - at).norm();
    at = v.origin;
  }
  out.sensorMovesLength += (pose.origin - at).norm();
}

// The poses of the targets the last report pushed, as a hint to the sensor (Sensor::prefetch).
void prefetchPushed(const Planner& planner, Sensor& sensor, std::vector<SensorPose>& poses) {
  if (!sensor.usesPrefetch()) return;
  const std::span<const Hypothesis> pushed = planner.lastPushed();
  if (pushed.empty()) return;
  poses.clear();
  for (const Hypothesis& h : pushed) poses.push_back(poseFor(h, sensor.standoff()));
  sensor.prefetch(poses);
}

}  // namespace

DriveResult drive(Planner& planner, Sensor& sensor, const Hypothesis& start, const DriveOptions& options,
                  const RobotInLoop* robot) {
  const std::size_t every = options.progressEvery == 0 ? 1 : options.progressEvery;
  const std::size_t observeEvery = options.observeEvery == 0 ? 1 : options.observeEvery;
  std::optional<AvoidingRobot> avoiding;
  if (robot && robot->avoid)
    avoiding.emplace(
        robot->robot, *robot->avoid, robot->motion,
        [&planner]() -> const std::vector<Eigen::Vector3d>& { return planner.result().points; },
        robot->workspace);
  std::optional<MotionPolicy> policy;
  if (robot)
    policy.emplace(avoiding ? *avoiding : robot->robot, robot->motion, robot->workspace, sensor.standoff(),
                   robot->step);

  const SensorPose startPose = poseFor(start, sensor.standoff());
  const bool reachable = !policy || policy->start(startPose);
  planner.begin(reachable ? firstTarget(sensor, policy ? *policy->startPose() : startPose) : start);

  DriveResult out;
  std::size_t count = 0;
  std::vector<SensorPose> ahead;
  for (;;) {
    if (cancelled(options)) {
      out.cancelled = planner.openTargets() > 0;
      break;
    }
    std::optional<MotionPolicy::Pick> pick;
    if (policy) {
      pick = policy->next(planner);
    } else if (std::optional<Hypothesis> h = planner.next()) {
      pick = MotionPolicy::Pick{*h, poseFor(*h, sensor.standoff())};
    }
    if (!pick) break;
    const std::optional<Measurement> m = sensor.measure(pick->pose);
    if (policy) planner.noteMove(policy->lastPickSeconds());
    planner.report(pick->target, pick->pose, m);
    if (avoiding) avoiding->expect(planner.lastPushed());
    if (policy) policy->measured(*pick, m.has_value());
    prefetchPushed(planner, sensor, ahead);
    countVisits(sensor, pick->pose, out);
    ++count;
    if (options.observe && count % observeEvery == 0) options.observe(planner.result());
    if (options.progress && count % every == 0)
      options.progress(
          {planner.result().probeCount(), planner.result().points.size(), planner.openTargets()});
  }
  if (policy) out.robot = policy->finish();
  if (avoiding) avoiding->finish(*out.robot);
  out.scan = planner.takeResult();
  return out;
}

}  // namespace csfa
