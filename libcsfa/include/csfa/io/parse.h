#pragma once
// The one parser for comma-separated numbers in options ("X,Y,Z", a pose, a box, six joint values).
// Every error is a ParameterError naming the option's key (error.h), e.g. "start: ...".
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

#include "csfa/geometry/aabb.h"
#include "csfa/robot/ur10e.h"

namespace csfa {

// Finite numbers separated by commas, as many as one of `counts`; `shape` names the expected form
// ("X,Y,Z") in the error message.
std::vector<double> parseNumbers(const std::string& text, const std::string& option,
                                 std::initializer_list<std::size_t> counts, const std::string& shape);
Eigen::Vector3d parseVec3(const std::string& text, const std::string& option);     // "X,Y,Z"
JointVector parseJointVector(const std::string& text, const std::string& option);  // "Q1,...,Q6"
// "X,Y,Z[,RX,RY,RZ]": mm, and a rotation vector in rad (axis * angle).
Eigen::Isometry3d parsePose(const std::string& text, const std::string& option);
// "MINX,MINY,MINZ,MAXX,MAXY,MAXZ", mm; an empty box (a MIN above its MAX) is an error.
Aabb parseBox(const std::string& text, const std::string& option);

// The inverse of parseNumbers for run.json and messages: shortest round-trip digits, comma-separated.
std::string formatNumbers(const double* values, std::size_t count);

}  // namespace csfa
