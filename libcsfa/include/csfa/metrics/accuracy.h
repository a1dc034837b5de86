#pragma once
// How wrong the measured surface is, against the true mesh: the distance of every measured point from
// the surface and the angle between every measured normal and the true normal at the surface point
// closest to it.
//
// "True normal" of a triangle mesh that stands for a smooth part: a face normal differs from the
// smooth surface's normal by up to about half the angle between neighbouring faces (0.3-0.6 degrees on
// the 150 mm sphere and bowl with their ~2-3 mm edges), which would swamp a sensor's own error. The
// default therefore interpolates crease-aware corner normals over the face (what a smooth surface
// through the vertices has); faces meeting at more than the crease angle keep their own normals, so
// real edges stay sharp. NormalTruth::Face measures against the face normal itself.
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

enum class NormalTruth {
  Smooth,  // barycentric blend of the face's corner normals (default)
  Face,    // the normal of the face the closest point lies on
};

struct AccuracyOptions {
  NormalTruth normalTruth = NormalTruth::Smooth;  // what the measured normal is compared with
  double creaseAngleDeg = 30.0;  // Smooth: a corner normal averages (angle-weighted) the faces at the
                                 // vertex within this angle of the face's own normal, degrees;
                                 // default 30; (0, 180]
};
void validate(const AccuracyOptions& options);  // throws ParameterError naming the field

// `normals` is empty (no normal error) or one unit normal per point, oriented to the sensor side like
// the mesh's faces. A closest point on an edge or vertex takes the truth of one of the faces there.
// Exact closest points (CGAL AABB tree), parallel over points; same inputs give the same report.
// Throws InputError on an empty mesh or when sizes disagree.
AccuracyReport evaluateAccuracy(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                                const std::vector<Eigen::Vector3d>& normals,
                                const AccuracyOptions& options = {});

// Mean, nearest-rank p99 and max of `values` (any order).
ErrorStats errorStats(std::vector<double> values);

}  // namespace csfa
