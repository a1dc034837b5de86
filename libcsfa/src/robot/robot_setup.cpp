#include "csfa/robot/robot_setup.h"

#include <cmath>
#include <limits>

#include "csfa/error.h"

namespace csfa {

void validate(const RobotSetup& o) {
  if (o.avoidance.measureBlocked && !o.avoidCollisions)
    throw ParameterError("measure_blocked", "needs --avoid-collisions");
  if (!o.avoidCollisions) {
    const RangeCameraOptions& c = o.avoidance.camera;
    const RangeCameraOptions d;
    const char* given = c.views != d.views   ? "avoid_views"
                        : c.every != d.every ? "avoid_view_every"
                        : c.rays != d.rays   ? "view_rays"
                        : c.fov != d.fov     ? "view_fov"
                        : c.range != d.range ? "view_range"
                        : c.noise != d.noise ? "view_noise"
                        : c.cell != d.cell   ? "view_cell"
                                             : nullptr;
    if (given) throw ParameterError(given, "needs --avoid-collisions");
  }
  if (!o.enabled()) {
    if (o.base || o.motionLimit || o.geometry.floor || o.checkCollisions)
      throw ParameterError(o.base              ? "base"
                           : o.geometry.floor  ? "floor"
                           : o.checkCollisions ? "check_collisions"
                                               : "motion_limit",
                           "needs a robot (robot ur10e)");
    if (o.avoidCollisions) throw ParameterError("avoid_collisions", "needs a robot (robot ur10e)");
    if (o.motion.convexRule) throw ParameterError("convex_rule", "needs a robot (robot ur10e)");
    return;
  }
  if (o.model != "ur10e") throw ParameterError("robot", "unknown robot '" + o.model + "' (expected ur10e)");
  if (!o.base) throw ParameterError("base", "is required with a robot: X,Y,Z[,RX,RY,RZ]");
  if (!(o.toolOffset >= 0.0 && o.toolOffset <= 1000.0))
    throw ParameterError("tool_offset", "must be in [0, 1000] mm, got " + formatNumber(o.toolOffset));
  if (o.motionLimit && !(*o.motionLimit >= 0.0 && std::isfinite(*o.motionLimit)))
    throw ParameterError("motion_limit", "must be >= 0 rad (0: none), got " + formatNumber(*o.motionLimit));
  validate(o.motion);
  validate(o.geometry);
  validate(o.avoidance);
}

Ur10eOptions ur10eOptions(const RobotSetup& o) {
  Ur10eOptions robot;
  if (o.base) robot.base = *o.base;
  robot.tool.translation().z() = o.toolOffset;
  robot.lower = o.lower;
  robot.upper = o.upper;
  validate(robot);
  return robot;
}

double defaultMotionLimit(double step, double kappa, double standoff, double toolOffset) {
  const DhTable dh = ur10eDh();
  const double a2 = std::abs(dh.a[1]), a3 = std::abs(dh.a[2]);
  const double gt = 2.0 * std::hypot(a2, a3) / (a2 * a3);  // rad per mm of tool travel
  const double gr = 1.0 + (dh.d[5] + toolOffset) * gt;     // rad per rad of tool rotation
  return 1.5 * std::sqrt(2.0) * step * ((1.0 + standoff * kappa) * gt + kappa * gr);
}

MotionOptions motionOptions(const RobotSetup& o, double step, std::optional<double> kappa, double standoff) {
  MotionOptions m = o.motion;
  if (o.motionLimit)
    m.motionLimit = *o.motionLimit > 0.0 ? *o.motionLimit : std::numeric_limits<double>::infinity();
  else if (kappa)
    m.motionLimit = defaultMotionLimit(step, *kappa, standoff, o.toolOffset);
  else  // no curvature to bound a step's turn by (--online, --leaf): no limit
    m.motionLimit = std::numeric_limits<double>::infinity();
  return m;
}

}  // namespace csfa
