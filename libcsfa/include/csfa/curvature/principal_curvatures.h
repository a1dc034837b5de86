#pragma once
// Per-vertex principal curvatures of a mesh (DESIGN.md "Data flow": curvature -> kappa_max -> leaf
// width). Each vertex gets a local height function fitted to the vertices within a geodesic radius
// (CGAL Monge_via_jet_fitting: a degree-`jetDegree` polynomial jet, then its Monge form), so a dense and
// a coarse tessellation of the same surface see the same neighbourhood and agree.
//
// Sign convention (relative to the sensor-side vertex normal n, DESIGN.md "Conventions"): a curvature is
// POSITIVE where the surface bends AWAY from n, i.e. where the part is convex as seen by the sensor.
//   - sphere of radius R seen from outside (normals outward):  k1 = k2 = +1/R
//   - bowl of radius R seen from inside (normals inward):      k1 = k2 = -1/R
//   - cylinder of radius R seen from outside:                  k1 = +1/R, k2 = 0
//   - saddle z = (x^2 - y^2) / (2R), normal +z, at the origin: k1 = +1/R (along y), k2 = -1/R (along x)
// Locally the surface is  h(u, v) = -(k1 u^2 + k2 v^2) / 2  along n, with u, v along d1, d2.
// Eq. (3) of the paper only needs |k|; the sign says on which side the surface turns.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa {

struct PrincipalCurvatureOptions {
  std::optional<double> radius;  // geodesic neighbourhood radius, mm; default radiusFactor x the
                                 // mean edge length; > 0
  double radiusFactor = 3.0;     // default radius in mean edge lengths; default 3; > 0
  int jetDegree = 2;             // degree of the fitted jet; default 2; in [2, 4]
  std::size_t minPoints = 0;     // fewest neighbourhood vertices (the vertex included); 0 = twice the
                                 // jet's coefficient count (d+1)(d+2)/2, i.e. 12 for degree 2;
                                 // never less than that count
  int maxGrowth = 6;             // a neighbourhood with too few vertices grows its radius by x1.5 up
                                 // to this many times, then InputError; default 6; in [0, 20]
};

struct PrincipalCurvatures {
  std::vector<double> k1;                // V, 1/mm, k1 >= k2 (sign convention above)
  std::vector<double> k2;                // V, 1/mm
  std::vector<Eigen::Vector3d> d1;       // V unit tangent directions of k1
  std::vector<Eigen::Vector3d> d2;       // V unit tangent directions of k2
  std::vector<Eigen::Vector3d> normals;  // V unit sensor-side vertex normals (area-weighted faces)
  std::vector<double> vertexArea;        // V, one third of the incident faces' area, mm^2
  double radius = 0.0;                   // neighbourhood radius asked for, mm
  double meanEdge = 0.0;                 // mean edge length of the mesh, mm
  std::size_t grown = 0;                 // vertices whose neighbourhood had to grow to reach minPoints
  std::size_t minNeighbourhood = 0;      // smallest neighbourhood used (vertex included)
  std::size_t maxNeighbourhood = 0;      // largest neighbourhood used
  double maxAbs(std::size_t v) const;    // max(|k1|, |k2|) at vertex v, 1/mm
};

// Throws ParameterError on bad options (message names the option), InputError on an empty mesh, on a
// vertex without faces, or when a neighbourhood cannot reach minPoints vertices (a tiny component, or a
// curved part meshed too coarsely) that are not all in one plane. A neighbourhood that short and flat (a
// flat face that a CAD export triangulates with its corners alone) gets curvature 0 and the tangent frame's
// directions, without a fit.
PrincipalCurvatures principalCurvatures(const TriangleMesh& mesh,
                                        const PrincipalCurvatureOptions& options = {});

// --- summary ---------------------------------------------------------------------------------------

// The curvature magnitude the leaf width is derived from (`csfa scan --auto-leaf`): the area-weighted
// 99.5% quantile of max(|k1|, |k2|). Area-weighted so that a mesh refined in one spot does not shift it;
// a high quantile rather than the maximum so that a few badly fitted vertices (rims, slivers) do not
// shrink every leaf of the octree.
inline constexpr double kRobustCurvatureQuantile = 0.995;

struct CurvatureSummaryOptions {
  std::vector<double> quantiles = {0.5, 0.9, 0.99, 0.999};  // reported quantiles of max(|k1|,|k2|); in [0,1]
  double robustQuantile = kRobustCurvatureQuantile;         // quantile used as robust maximum; in [0,1]
  int bins = 40;                                            // histogram bins over [0, maxAbs]; in [1, 10000]
  std::optional<double> step;                               // step d for the Eq. (3) leaf width, mm; > 0
};

struct CurvatureSummary {
  std::size_t vertices = 0;
  double area = 0.0;                             // mm^2 (sum of vertex areas)
  double maxAbs = 0.0;                           // max over vertices of max(|k1|,|k2|), 1/mm
  double maxK1 = 0.0, minK2 = 0.0;               // extremes of the signed curvatures, 1/mm
  std::vector<std::array<double, 2>> quantiles;  // {q, value 1/mm}, area-weighted
  double robustQuantile = kRobustCurvatureQuantile;
  double robustMax = 0.0;              // area-weighted robustQuantile of max(|k1|,|k2|)
  std::vector<double> binEdges;        // bins + 1 edges over [0, maxAbs], 1/mm
  std::vector<std::size_t> binCounts;  // vertices per bin
  std::vector<double> binAreas;        // vertex area per bin, mm^2
  double maxStep = 0.0;                // Eq. (3) has no positive leaf above this step
                                       // for robustMax: 2 / robustMax, mm (inf if flat)
  std::optional<double> step;          // the step asked for, mm
  std::optional<double> leafWidth;     // Eq. (3) at step with robustMax, mm (unset when
                                       // step >= maxStep)
};

// Throws ParameterError on bad options.
CurvatureSummary summarizeCurvature(const PrincipalCurvatures& curvatures,
                                    const CurvatureSummaryOptions& options = {});

// Area-weighted quantile q of `values` (weights >= 0): the smallest value v such that the weight of
// values <= v is at least q of the total. Throws ParameterError for q outside [0, 1] or empty input.
double weightedQuantile(const std::vector<double>& values, const std::vector<double>& weights, double q);

}  // namespace csfa
