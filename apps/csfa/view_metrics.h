#pragma once
// Per-point quantities `csfa view` colours a scan by.
#include <Eigen/Core>
#include <vector>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa::cli {

// Distance from each point to the nearest *other* point of the cloud, mm (+inf for a single point).
std::vector<double> nearestNeighbourDistances(const std::vector<Eigen::Vector3d>& points);

// Exact distance from each point to the mesh surface, mm (the point error of a scan against its part).
// Faces are bucketed into a uniform grid so that each query runs closestPoint over the few faces near
// it; a query farther than one cell from every bucketed face falls back to the whole mesh.
std::vector<double> distancesToMesh(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points);

}  // namespace csfa::cli
