#pragma once
// The post-processing step of the paper ("rasterisation is achieved in post-processing"): from the
// points and normals a finished scan discovered, an ordered raster path for the NDT pass.
//
// How the rows are made. Each point gets a row direction t (the reference direction projected into its
// tangent plane) and a cross direction c = n x t. Two surface coordinates are fitted by least squares
// over the k-nearest-neighbour graph of the cloud: u with grad u = t and v with grad v = c (on a
// developable part along its straight generators both are arc lengths; on a doubly curved part the
// field is not integrable and v is its best fit, so rows are as parallel as the surface allows). Rows
// are the lines v = v0 + k d, waypoints the points u = u0 + m d along them (the lattice is anchored at
// the smallest u and v, so a scan on a grid of pitch d gets its own points back). A waypoint exists
// where it stands on a discovered point (within d/4 in (u, v)) or lies between discovered points on
// both sides of it, along the row or across it, within `gapRadius` d; its position is the nearest such
// point moved in its tangent plane by the (u, v) offset, its normal that point's. A row segment is a
// run of consecutive existing waypoints (and ends where two of them lie more than 1.5 d apart): it
// never spans a hole or cut-out, and never reaches beyond the discovered region's edge. Where its end
// waypoint stops short of that edge, the discovered point on its row (within d/2 across) farthest
// beyond the end, by more than d/4 and at most d, is added at that end, so rows run to the edge.
// Row segments are driven boustrophedon-wise: from the first row's first segment on, the next is the
// unvisited segment whose nearer end is nearest (ties: lower row, lower u), entered at that end.
// Each connected part of the cloud (neighbours within `linkRadius` d) is parametrised on its own, by one
// chart. A surface closed across the rows (a sphere, a pipe or a torus scanned all round) has no such
// chart: its fitted coordinates tear, and the raster reaches only a strip of it (pointsReached). There
// the cloud is split into cube-face charts instead: each point goes to the world axis its normal lies
// nearest (with the sign), each chart's parts are parametrised on their own, with rows along the
// reference projected off the chart's axis, and their segments are driven as one raster. The charts
// are kept when they reach more of the points; the seams between them cost jumps.
// Large parts. The fit of a part is a sparse Cholesky factorisation, whose cost grows faster than the
// part. A part of more than `fitPoints` points is cut into tiles of at most that many (halved at the
// median along the longest axis of their box, in turn), and each tile is fitted alone (in parallel).
// The tiles' coordinates are then stitched by one constant per tile and connected piece of it, fitted
// by least squares to the graph's edges between them. On a developable part the result is the whole
// part's fit; elsewhere it spreads the stretch tile by tile.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace csfa {

struct RasterOptions {
  double spacing = 3.0;                   // pitch d between rows and between waypoints, mm; (0, 1000]
  std::optional<Eigen::Vector3d> prefer;  // row direction, projected into each tangent plane; finite,
                                          // non-zero, not along the normal everywhere; default none:
                                          // the cloud's principal axis (see rasterDirection)
  double gapRadius = 1.05;        // a waypoint needs a discovered point within this many d: one step (the
                                  // coverage radius) and 5 % for noise and chords; [0.5, 1.5]
  double linkRadius = 2.0;        // graph neighbours lie within this many d; [1, 5]
  std::size_t neighbours = 8;     // k of the neighbour graph; [4, 32]
  std::size_t fitPoints = 50000;  // a part of more points is fitted in tiles of at most this many,
                                  // stitched by one constant per tile (above); [1000, 1e8]
};
void validate(const RasterOptions& options);  // throws ParameterError naming the option

template <class Fields>
void describeFields(RasterOptions& o, Fields&& f) {
  f("spacing", o.spacing, "Raster pitch d, mm, in (0, 1000] (default: the scan's step)");
  f("prefer", o.prefer,
    "Row direction DX,DY,DZ, projected into each tangent plane (default: principal axis)");
}

// The reference row direction when none is preferred: the principal axis of the points (largest
// variance); when the two largest variances are within 5 % (a square plate, a bowl) there is no clear
// principal axis and the world axis x, y or z with the largest extent of the points' box is taken
// instead (the first of those within 5 % of the largest). Unit, its largest component positive.
Eigen::Vector3d rasterDirection(const std::vector<Eigen::Vector3d>& points, std::string* source = nullptr);

struct RasterSegment {
  std::size_t first = 0;  // index of its first waypoint in RasterPath::points
  std::size_t count = 0;  // waypoints, consecutive ones d apart in (u, v)
  std::size_t row = 0;    // row index (rows of all connected parts numbered together)
};

struct RasterPath {
  std::vector<Eigen::Vector3d> points;                   // waypoints in driving order, mm
  std::vector<Eigen::Vector3d> normals;                  // unit, towards the sensor side
  std::vector<RasterSegment> segments;                   // row segments in driving order
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // the reference row direction used (unit)
  std::string directionSource;                           // "prefer", "principal axis" or "world axis"
  std::size_t rows = 0;                                  // rows holding at least one waypoint
  std::size_t parts = 0;                                 // connected parts of the cloud
  std::size_t charts = 0;      // parametrised patches: the parts, or, where one chart per part tore, the
                               // parts of the cube-face charts (above)
  double length = 0.0;         // path length through all waypoints in order, mm
  std::size_t jumps = 0;       // moves between consecutive waypoints longer than 2 d
  double jumpLength = 0.0;     // their total length, mm
  double maxRowSpacing = 0.0;  // largest distance between consecutive waypoints of one segment, mm
  // Share of the scan's points within d of a waypoint (no mesh needed). A lattice of pitch d reaches
  // every point within d/sqrt(2); where the rows cannot follow the reference direction (it runs along
  // the normal across a region, or the fitted coordinates tear round it) the share falls.
  double pointsReached = 0.0;
};

// Throws InputError on an empty cloud, sizes that differ, non-finite or zero normals, and
// ParameterError on bad options (a --prefer along the normal at every point names "prefer").
RasterPath rasterPath(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                      const RasterOptions& options);

}  // namespace csfa
