#pragma once
// The rows the robot experiments share (experiments/robot_study, experiments/reach_study): the scan
// options of a (piece, base, policy) row and the base's name in the tables.
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"
#include "known_pieces.h"

namespace csfa::experiments {

// The robot bases of the README's tests and the experiments, mm.
inline std::vector<Eigen::Vector3d> robotBases() { return {{-650.0, 0.0, -300.0}, {0.0, -700.0, -300.0}}; }

enum class RobotPolicy { Plain, MotionLimit, Avoid };

// `csfa scan --piece P --online --step D --robot ur10e --base B --check-collisions` with the policy's
// options (--motion-limit L for MotionLimit and Avoid, --avoid-collisions for Avoid), creased pieces
// with the crease retries.
inline SimulatedScanOptions robotRowOptions(const meshes::PieceInfo& piece, const Eigen::Vector3d& base,
                                            RobotPolicy policy, double step, double motionLimit) {
  SimulatedScanOptions o;
  o.step = step;
  o.online = true;
  if (piece.creased) o.creaseRetry = "on";
  o.robot.model = "ur10e";
  o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(base));
  o.robot.checkCollisions = true;
  o.robot.motionLimit = policy == RobotPolicy::Plain ? 0.0 : motionLimit;  // 0: none
  o.robot.avoidCollisions = policy == RobotPolicy::Avoid;
  return o;
}

// "x/y/z" in the tables' base_mm column.
inline std::string baseName(const Eigen::Vector3d& b) {
  char s[64];
  std::snprintf(s, sizeof s, "%g/%g/%g", b.x(), b.y(), b.z());
  return s;
}

}  // namespace csfa::experiments
