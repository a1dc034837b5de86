#pragma once
// Versions of csfa and the libraries it was built with, for run.json.
#include <string>
#include <utility>
#include <vector>

namespace csfa {

// (name, version) pairs: csfa, CGAL, PCL, Embree, assimp, Eigen, compiler; fixed order.
std::vector<std::pair<std::string, std::string>> libraryVersions();

}  // namespace csfa
