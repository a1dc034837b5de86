#include "csfa/robot/robot_setup.h"

#include <cmath>

#include "csfa/error.h"

namespace csfa {

void validate(const RobotSetup& o) {
  if (!o.enabled()) {
    if (o.base || std::isfinite(o.motion.motionLimit) || o.geometry.floor || o.checkCollisions)
      throw ParameterError(o.base              ? "base"
                           : o.geometry.floor  ? "floor"
                           : o.checkCollisions ? "check_collisions"
                                               : "motion_limit",
                           "needs a robot (robot ur10e)");
    if (o.avoidCollisions) throw ParameterError("avoid_collisions", "needs a robot (robot ur10e)");
    return;
  }
  if (o.model != "ur10e") throw ParameterError("robot", "unknown robot '" + o.model + "' (expected ur10e)");
  if (!o.base) throw ParameterError("base", "is required with a robot: X,Y,Z[,RX,RY,RZ]");
  if (!(o.toolOffset >= 0.0 && o.toolOffset <= 1000.0))
    throw ParameterError("tool_offset", "must be in [0, 1000] mm, got " + formatNumber(o.toolOffset));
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

}  // namespace csfa
