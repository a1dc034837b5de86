#pragma once
// Per-point quantities `csfa view` colours a scan by.
#include <Eigen/Core>
#include <vector>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa::cli {

struct MeshProximity {
  std::vector<double> distance;         // per point: exact distance to the surface, mm (the point error)
  std::vector<Eigen::Vector3d> normal;  // per point: unit normal (sensor side) of the nearest face
};

// Nearest surface point of the mesh for each point. Faces are bucketed into a uniform grid so that each
// query runs closestPoint over the few faces near it; a query farther than one cell from every bucketed
// face falls back to the whole mesh.
MeshProximity proximityToMesh(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points);

}  // namespace csfa::cli
