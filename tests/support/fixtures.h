#pragma once
// Small meshes built once and shared by tests.
#include <filesystem>
#include <string>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa::testing {

// Square [-h, h]^2 at height z, two triangles per cell of `n` x `n`, normals +z.
inline TriangleMesh gridPlane(double h, int n, double z = 0.0) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.emplace_back(-h + 2 * h * i / n, -h + 2 * h * j / n, z);
  auto id = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

// A fresh empty folder under the system temp folder.
inline std::filesystem::path freshTempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("csfa_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace csfa::testing
