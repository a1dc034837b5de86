#pragma once
// How complete and how efficient a scan is, against a ground truth the scan never saw: a seeded uniform
// area sampling of the mesh.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa {

struct CoverageOptions {
  double step = 3.0;        // d: a sample is covered when a discovered point is within d, mm;
                            // in (0, 1000] (the planner's range)
  double rimBand = 5.0;     // samples closer than this to a boundary edge are excluded from
                            // `coverage` (a sensor of beam radius r cannot centre on a rim), mm;
                            // default 5 (the beam radius); in [0, 100] (the beam radius's range)
  std::size_t samples = 0;  // ground-truth sample count; 0 = 4 per d^2 of area, within [2e4, 4e6];
                            // else in [1000, 2e7] (fewer cannot resolve 0.1 % of coverage)
  std::uint64_t seed = 1;   // ground-truth sampling seed
};
void validate(const CoverageOptions& options);

struct CoverageReport {
  std::size_t samples = 0;      // ground-truth samples drawn
  std::size_t rimSamples = 0;   // of which within rimBand of a boundary edge
  double coverage = 0.0;        // fraction of non-rim samples within d of a discovered point
  double rasterCoverage = 0.0;  // fraction of non-rim samples within d / sqrt(2) of a point: what
                                // an ideal square raster of pitch d covers completely (stricter)
  double rawCoverage = 0.0;     // fraction of all samples within d
  double largestGap = 0.0;      // max over non-rim samples of the distance to the nearest point, mm
  double largestGapRaw = 0.0;   // the same over all samples, mm
  double area = 0.0;            // mesh area, mm^2
  std::size_t points = 0;       // discovered points
  double overSampling = 0.0;    // points d^2 / area (1 = an ideal raster of pitch d)
  std::size_t effectiveSamples() const { return samples - rimSamples; }
  // Every sample lies in the rim band: coverage, rasterCoverage and largestGap count none (0 here; null
  // in metrics.json).
  bool countsNoSample() const { return samples > 0 && effectiveSamples() == 0; }
};

// The ground truth of a mesh for given options: the seeded samples and which of them lie in the rim
// band. Drawing it is most of the cost of an evaluation; sweeps over one mesh draw it once.
struct GroundTruth {
  CoverageOptions options;
  double area = 0.0;                     // mesh area, mm^2
  std::vector<Eigen::Vector3d> samples;  // mm
  std::vector<bool> rim;                 // per sample: within options.rimBand of a boundary edge
};
// Throws InputError on an empty mesh, ParameterError on bad options.
GroundTruth makeGroundTruth(const TriangleMesh& mesh, const CoverageOptions& options);

// Coverage of `points` against a ground truth (exact nearest neighbours, nanoflann).
CoverageReport evaluateCoverage(const GroundTruth& truth, const std::vector<Eigen::Vector3d>& points);

// makeGroundTruth + evaluateCoverage.
CoverageReport evaluateCoverage(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                                const CoverageOptions& options);

// Distance from each query to the nearest of `points` (exact, nanoflann k-d tree in double precision);
// +inf when `points` is empty.
std::vector<double> nearestDistances(const std::vector<Eigen::Vector3d>& points,
                                     const std::vector<Eigen::Vector3d>& queries);

// Distance from each point to the nearest other of `points` (0 for a duplicate), mm; +inf when there is
// no other point.
std::vector<double> nearestNeighbourDistances(const std::vector<Eigen::Vector3d>& points);

// Distance from each query to the nearest boundary edge of `mesh`, computed exactly against the edge
// segments near each query; +inf where no boundary edge lies within `maxDistance` (always, for a
// closed mesh).
std::vector<double> distancesToBoundary(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& queries,
                                        double maxDistance);

}  // namespace csfa
