#include "csfa/io/versions.h"

#include <CGAL/version.h>
#include <assimp/version.h>
#include <embree3/rtcore_config.h>
#include <pcl/pcl_config.h>

#include <Eigen/Core>

namespace csfa {

std::vector<std::pair<std::string, std::string>> libraryVersions() {
  const std::string assimp = std::to_string(aiGetVersionMajor()) + "." + std::to_string(aiGetVersionMinor()) +
                             "." + std::to_string(aiGetVersionPatch());
  return {
      {"csfa", CSFA_VERSION},
      {"CGAL", CGAL_VERSION_STR},
      {"PCL", PCL_VERSION_PRETTY},
      {"Embree", RTC_VERSION_STRING},
      {"assimp", assimp},
      {"Eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                    std::to_string(EIGEN_MINOR_VERSION)},
      {"compiler", __VERSION__},
  };
}

}  // namespace csfa
