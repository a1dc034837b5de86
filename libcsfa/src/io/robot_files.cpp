#include "csfa/io/robot_files.h"

#include <cstdio>
#include <sstream>
#include <string>

#include "csfa/io/scan_files.h"

namespace csfa {

namespace {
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

}  // namespace csfa
