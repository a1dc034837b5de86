#pragma once
// Seeded uniform area sampling of a mesh: the ground truth the metrics compare a scan against.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa {

struct SampleOptions {
  std::size_t count = 100000;  // number of samples; default 1e5; must be >= 1
  std::uint64_t seed = 1;      // RNG seed; same seed and mesh give identical samples
  bool normals = true;  // also the face normals; false: `normals` stays empty (the points are the same)
};

struct SurfaceSamples {
  std::vector<Eigen::Vector3d> points;   // mm
  std::vector<Eigen::Vector3d> normals;  // unit face normals, sensor side
};

SurfaceSamples sampleSurface(const TriangleMesh& mesh, const SampleOptions& options);

}  // namespace csfa
