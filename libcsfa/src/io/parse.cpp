#include "csfa/io/parse.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

#include "csfa/error.h"

namespace csfa {

namespace {
// One number: the whole of `part`, finite. std::from_chars is locale-free and reports overflow.
bool parseOne(const std::string& part, double& v) {
  std::size_t begin = part.find_first_not_of(' ');
  if (begin == std::string::npos) return false;
  if (part[begin] == '+') ++begin;
  const char* first = part.data() + begin;
  const char* last = part.data() + part.size();
  const auto r = std::from_chars(first, last, v);
  return r.ec == std::errc() && r.ptr == last && std::isfinite(v);
}
}  // namespace

std::vector<double> parseNumbers(const std::string& text, const std::string& option,
                                 std::initializer_list<std::size_t> counts, const std::string& shape) {
  std::vector<double> v;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = text.find(',', begin);
    const std::string part =
        text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    double x = 0.0;
    if (!parseOne(part, x))
      throw ParameterError(
          option, "'" + part + "' in '" + text + "' is not a finite number (expected " + shape + ")");
    v.push_back(x);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  if (std::find(counts.begin(), counts.end(), v.size()) == counts.end())
    throw ParameterError(
        option, "'" + text + "' has " + std::to_string(v.size()) + " numbers (expected " + shape + ")");
  return v;
}

Eigen::Vector3d parseVec3(const std::string& text, const std::string& option) {
  const std::vector<double> v = parseNumbers(text, option, {3}, "X,Y,Z");
  return {v[0], v[1], v[2]};
}

JointVector parseJointVector(const std::string& text, const std::string& option) {
  const std::vector<double> v = parseNumbers(text, option, {6}, "Q1,...,Q6");
  return Eigen::Map<const JointVector>(v.data());
}

Eigen::Isometry3d parsePose(const std::string& text, const std::string& option) {
  const std::vector<double> v = parseNumbers(text, option, {3, 6}, "X,Y,Z[,RX,RY,RZ]");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  if (v.size() == 6) {
    const Eigen::Vector3d r(v[3], v[4], v[5]);
    if (r.norm() > 0.0) pose.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  }
  return pose;
}

Aabb parseBox(const std::string& text, const std::string& option) {
  const std::vector<double> v = parseNumbers(text, option, {6}, "MINX,MINY,MINZ,MAXX,MAXY,MAXZ");
  Aabb box{Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5])};
  if (box.empty()) throw ParameterError(option, "the box is empty (a MIN exceeds its MAX)");
  return box;
}

std::string formatNumbers(const double* values, std::size_t count) {
  std::string s;
  char buf[32];
  for (std::size_t i = 0; i < count; ++i) {
    const auto r = std::to_chars(buf, buf + sizeof buf, values[i] + 0.0);
    if (i) s += ',';
    s.append(buf, r.ptr);
  }
  return s;
}

}  // namespace csfa
