#pragma once
// The toolkit's plain mesh type: an indexed triangle list in mm, welded (triangles that share a position
// share a vertex index). Faces are oriented so that their right-handed normal points to the sensor side.
// Library types (CGAL Surface_mesh, Embree scenes) are built from it inside the .cpp files.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "csfa/geometry/aabb.h"

namespace csfa {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;            // V positions, mm
  std::vector<std::array<std::uint32_t, 3>> faces;  // F vertex-index triples, counter-clockwise seen
                                                    // from the sensor side
};

Aabb boundingBox(const TriangleMesh& mesh);
double surfaceArea(const TriangleMesh& mesh);                            // mm^2
double faceArea(const TriangleMesh& mesh, std::size_t face);             // mm^2
Eigen::Vector3d faceNormal(const TriangleMesh& mesh, std::size_t face);  // unit; zero if degenerate

// Edges used by exactly one face (the mesh's rims and hole borders), as vertex-index pairs.
std::vector<std::array<std::uint32_t, 2>> boundaryEdges(const TriangleMesh& mesh);

struct ClosestPoint {
  Eigen::Vector3d point;   // closest point on the surface, mm
  Eigen::Vector3d normal;  // unit normal of the face it lies on (sensor side)
  std::size_t face = 0;
  double distance = 0.0;  // mm
};
// Closest surface point to `query` (exhaustive over faces; meant for one-off queries such as the start
// point). Throws InputError on an empty mesh.
ClosestPoint closestPoint(const TriangleMesh& mesh, const Eigen::Vector3d& query);

}  // namespace csfa
