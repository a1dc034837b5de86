#pragma once
// How wrong the measured surface is, against the true mesh: the distance of every measured point from
// the surface and the angle between every measured normal and the true normal at the surface point
// closest to it (the normal of the face that point lies on).
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa {

struct ErrorStats {
  std::size_t count = 0;  // values summarised
  double mean = 0.0;
  double p99 = 0.0;  // nearest-rank 99th percentile: the ceil(0.99 count)-th smallest value
  double max = 0.0;  // all three are 0 when count is 0
};

struct AccuracyReport {
  ErrorStats pointErrorMm;    // distance from each point to the mesh, mm
  ErrorStats normalErrorDeg;  // angle between each normal and the true normal at its closest point, deg
};

// `normals` is empty (no normal error) or one unit normal per point, oriented to the sensor side like
// the mesh's faces. A closest point on an edge or vertex takes the normal of one of the faces there.
// Exact closest points (CGAL AABB tree), parallel over points; same inputs give the same report.
// Throws InputError on an empty mesh or when sizes disagree.
AccuracyReport evaluateAccuracy(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                                const std::vector<Eigen::Vector3d>& normals);

// Mean, nearest-rank p99 and max of `values` (any order).
ErrorStats summarize(std::vector<double> values);

}  // namespace csfa
