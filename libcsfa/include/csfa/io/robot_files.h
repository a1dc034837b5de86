#pragma once
// Files of a scan with the robot in the loop (robot/motion_policy.h). Fixed "%.9f" formatting, so the
// same scan gives byte-identical files.
#include <filesystem>

#include "csfa/robot/motion_policy.h"

namespace csfa {

// joints.csv: one row per move: index,kind,probe,q1..q6 (rad),cost,seconds.
void writeJointsCsv(const std::filesystem::path& path, const RobotScanReport& report);
// path_robodk.csv: one row per visited target, x,y,z,i,j,k: TCP position (mm) and tool z axis (the beam
// direction, unit), no header (RoboDK's curve import format).
void writeRoboDkCsv(const std::filesystem::path& path, const RobotScanReport& report);

}  // namespace csfa
