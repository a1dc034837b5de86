#pragma once
// Principal curvatures from measured points and normals alone (no mesh): what a scan knows about the
// surface it has discovered so far, so that the curvature can be estimated online instead of asked for.
//
// Method: the shape operator S maps a tangent displacement to the change of the unit normal,
// dn = S dp (Weingarten). At each point, with a tangent basis (t1, t2) of its normal, every neighbour
// within `radius` gives two linear equations  (dn.t1, dn.t2) = S (dp.t1, dp.t2)  for the three entries of
// the symmetric 2x2 S; the least-squares S's eigenvalues are k1 >= k2. Sign convention as in
// principal_curvatures.h (positive = convex as seen from the normal side): a sphere with outward normals
// has n = p / R, dn = dp / R, k = +1/R.
// Exact for spheres, cylinders and planes (n is affine in p there); elsewhere the error is first order in
// radius x |dk/ds|. Normal noise sigma (rad) gives a curvature noise of about sigma / (rms neighbour
// distance x sqrt(neighbours)).
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace csfa {

struct NormalCurvatureOptions {
  double radius = 10.0;           // neighbourhood radius, mm; default 10 (about 3 steps of 3 mm); > 0
  std::size_t minNeighbours = 5;  // fewer neighbours (the point excluded) than this: no estimate (NaN);
                                  // default 5 (3 unknowns, 2 equations each, margin for noise); >= 2
};

struct NormalCurvatures {
  std::vector<double> k1;               // N, 1/mm (NaN where the neighbourhood is too small)
  std::vector<double> k2;               // N, 1/mm
  std::vector<std::size_t> neighbours;  // N, neighbours used
  std::size_t estimated = 0;            // points with an estimate
};

// points, normals: N positions (mm) and unit normals (sensor side). Deterministic; parallel (TBB) with
// identical results. Throws ParameterError on bad options or mismatched sizes.
NormalCurvatures curvaturesFromNormals(const std::vector<Eigen::Vector3d>& points,
                                       const std::vector<Eigen::Vector3d>& normals,
                                       const NormalCurvatureOptions& options = {});

// The q quantile (0..1, unweighted, nearest rank) of max(|k1|, |k2|) over the points with an estimate;
// 0 when there is none. Throws ParameterError for q outside [0, 1].
double normalCurvatureQuantile(const NormalCurvatures& curvatures, double q);

}  // namespace csfa
