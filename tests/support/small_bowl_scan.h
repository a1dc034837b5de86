#pragma once
// The avoidance tests' small case: a bowl of radius 80 mm scanned from inside, online at d = 10 mm, by the
// avoiding UR10e at base (-650, 0, -300) with a motion limit of 0.5 rad. Near its wall the wrist does not
// fit, so some measuring poses are refused.
#include <Eigen/Geometry>

#include "csfa/scan/simulated_scan.h"

namespace csfa::testing {

inline SimulatedScanOptions smallBowlAvoidingScan() {
  SimulatedScanOptions o;
  o.step = 10.0;
  o.online = true;
  o.robot.model = "ur10e";
  o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(-650.0, 0.0, -300.0));
  o.robot.motionLimit = 0.5;
  o.robot.avoidCollisions = true;
  return o;
}

}  // namespace csfa::testing
