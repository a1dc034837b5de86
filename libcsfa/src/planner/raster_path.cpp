#include "csfa/planner/raster_path.h"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "csfa/error.h"
#include "csfa/geometry/tangent_frame.h"
#include "metrics/internal/point_kd_tree.h"

namespace csfa {

void validate(const RasterOptions& o) {
  if (!(o.spacing > 0.0 && o.spacing <= 1000.0))
    throw ParameterError("spacing", "must be in (0, 1000] mm, got " + formatNumber(o.spacing));
  if (o.prefer && (!o.prefer->allFinite() || !(o.prefer->norm() > 0.0)))
    throw ParameterError("prefer", "must be a finite non-zero direction");
  if (!(o.gapRadius >= 0.5 && o.gapRadius <= 1.5))
    throw ParameterError("gap_radius", "must be in [0.5, 1.5] steps, got " + formatNumber(o.gapRadius));
  if (!(o.linkRadius >= 1.0 && o.linkRadius <= 5.0))
    throw ParameterError("link_radius", "must be in [1, 5] steps, got " + formatNumber(o.linkRadius));
  if (o.neighbours < 4 || o.neighbours > 32)
    throw ParameterError("neighbours", "must be in [4, 32], got " + std::to_string(o.neighbours));
  if (o.fitPoints < 1000 || o.fitPoints > 100'000'000)
    throw ParameterError("fit_points", "must be in [1000, 1e8], got " + std::to_string(o.fitPoints));
}

namespace {

// Unit, its largest component positive (a direction's sign fixed so the same cloud gives the same rows).
Eigen::Vector3d canonical(Eigen::Vector3d v) {
  v.normalize();
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  return v[k] < 0.0 ? Eigen::Vector3d(-v) : v;
}

using internal::KdTree;
using internal::PointsAdaptor;

using Edge = std::pair<std::size_t, std::size_t>;  // i < j

// Edges to the k nearest neighbours within `radius`, each once, sorted.
std::vector<Edge> neighbourGraph(const std::vector<Eigen::Vector3d>& p, std::size_t k, double radius) {
  const PointsAdaptor adaptor{p};
  KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(12));
  const std::size_t want = std::min(k + 1, p.size());
  std::vector<std::size_t> idx(want);
  std::vector<double> dist(want);
  std::vector<Edge> edges;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t n = tree.knnSearch(p[i].data(), want, idx.data(), dist.data());
    for (std::size_t m = 0; m < n; ++m)
      if (idx[m] != i && dist[m] <= radius * radius)
        edges.emplace_back(std::min(i, idx[m]), std::max(i, idx[m]));
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

// Connected part of every point (numbered by their first point).
std::vector<std::size_t> components(std::size_t n, const std::vector<Edge>& edges, std::size_t& count) {
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (const auto& [i, j] : edges) {
    const std::size_t a = find(i), b = find(j);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<std::size_t> label(n), id(n, n);
  count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = find(i);
    if (id[r] == n) id[r] = count++;
    label[i] = id[r];
  }
  return label;
}

// The edge's row and cross offsets: t_ij . (p_j - p_i) and c_ij . (p_j - p_i), with t_ij, c_ij the two
// ends' directions averaged.
Eigen::Vector2d edgeOffsets(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& t,
                            const std::vector<Eigen::Vector3d>& c, std::size_t i, std::size_t j) {
  const Eigen::Vector3d delta = p[j] - p[i];
  return {(t[i] + t[j]).normalized().dot(delta), (c[i] + c[j]).normalized().dot(delta)};
}

// x_b - x_a wanted to be `offset` (for u and for v).
struct Difference {
  Eigen::Index a = 0, b = 0;
  Eigen::Vector2d offset;
};

// Least squares over n unknowns for u and v at once: the sum over the differences of
// (x_b - x_a - offset)^2, with a tiny ridge term fixing the free constant (the right-hand side has zero
// sum, so the mean is ~0). `what` names the fit in the error.
std::pair<Eigen::VectorXd, Eigen::VectorXd> fitDifferences(Eigen::Index n,
                                                           const std::vector<Difference>& diffs,
                                                           const char* what) {
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::VectorXd bu = Eigen::VectorXd::Zero(n), bv = Eigen::VectorXd::Zero(n);
  for (const Difference& e : diffs) {
    triplets.emplace_back(e.a, e.a, 1.0);
    triplets.emplace_back(e.b, e.b, 1.0);
    triplets.emplace_back(e.a, e.b, -1.0);
    triplets.emplace_back(e.b, e.a, -1.0);
    bu[e.b] += e.offset.x();
    bu[e.a] -= e.offset.x();
    bv[e.b] += e.offset.y();
    bv[e.a] -= e.offset.y();
  }
  for (Eigen::Index i = 0; i < n; ++i) triplets.emplace_back(i, i, 1e-9);
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
  if (solver.info() != Eigen::Success)
    throw InputError(std::string("raster: ") + what + " could not be fitted");
  return {solver.solve(bu), solver.solve(bv)};
}

// Least-squares fields u, v over one part's points (global indices `members`, local edges): u_j - u_i =
// t_ij . (p_j - p_i), v_j - v_i = c_ij . (p_j - p_i) (edgeOffsets).
void fitCoordinates(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& t,
                    const std::vector<Eigen::Vector3d>& c, const std::vector<std::size_t>& members,
                    const std::vector<Edge>& edges, std::vector<double>& u, std::vector<double>& v) {
  std::vector<Difference> diffs;
  diffs.reserve(edges.size());
  for (const auto& [a, b] : edges)
    diffs.push_back({static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b),
                     edgeOffsets(p, t, c, members[a], members[b])});
  const auto [su, sv] =
      fitDifferences(static_cast<Eigen::Index>(members.size()), diffs, "the surface coordinates");
  for (std::size_t i = 0; i < members.size(); ++i) {
    u[members[i]] = su[static_cast<Eigen::Index>(i)];
    v[members[i]] = sv[static_cast<Eigen::Index>(i)];
  }
}

// Local indices `ids` (into `members`) cut into tiles of at most `most`: halved at the median along the
// longest axis of their box (ties by index), in turn. Appends each tile's ids to `tiles`.
void cutTiles(const std::vector<Eigen::Vector3d>& p, const std::vector<std::size_t>& members,
              std::vector<std::size_t> ids, std::size_t most, std::vector<std::vector<std::size_t>>& tiles) {
  if (ids.size() <= most) {
    tiles.push_back(std::move(ids));
    return;
  }
  Eigen::Vector3d lo = p[members[ids[0]]], hi = lo;
  for (const std::size_t a : ids) {
    lo = lo.cwiseMin(p[members[a]]);
    hi = hi.cwiseMax(p[members[a]]);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const auto mid = ids.begin() + static_cast<std::ptrdiff_t>(ids.size() / 2);
  std::nth_element(ids.begin(), mid, ids.end(), [&](std::size_t a, std::size_t b) {
    const double pa = p[members[a]][axis], pb = p[members[b]][axis];
    return pa != pb ? pa < pb : a < b;
  });
  cutTiles(p, members, std::vector<std::size_t>(ids.begin(), mid), most, tiles);
  cutTiles(p, members, std::vector<std::size_t>(mid, ids.end()), most, tiles);
}

// fitCoordinates for a part of more than `most` points (RasterOptions::fitPoints): each tile fitted
// alone, then one constant per block (a tile's connected piece) for u and one for v, fitted by least
// squares to the edges between blocks (sum over them of (c_b - c_a + u_b - u_a - du)^2, a tiny ridge for
// the free constant), added to the block's coordinates.
void fitInTiles(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& t,
                const std::vector<Eigen::Vector3d>& c, const std::vector<std::size_t>& members,
                const std::vector<Edge>& edges, std::size_t most, std::vector<double>& u,
                std::vector<double>& v) {
  std::vector<std::size_t> all(members.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  std::vector<std::vector<std::size_t>> tiles;
  cutTiles(p, members, std::move(all), most, tiles);
  std::vector<std::size_t> tileOf(members.size()), at(members.size());
  for (std::size_t k = 0; k < tiles.size(); ++k)
    for (std::size_t i = 0; i < tiles[k].size(); ++i) {
      tileOf[tiles[k][i]] = k;
      at[tiles[k][i]] = i;
    }
  std::vector<std::vector<Edge>> tileEdges(tiles.size());
  for (const auto& [a, b] : edges)
    if (tileOf[a] == tileOf[b]) tileEdges[tileOf[a]].emplace_back(at[a], at[b]);
  // The tiles' fits, in parallel (each writes its own points' u and v only); then the blocks: the
  // connected pieces of the tiles, numbered tile by tile.
  std::vector<std::vector<std::size_t>> pieceOf(tiles.size());
  std::vector<std::size_t> pieceCount(tiles.size(), 0);
  tbb::parallel_for(std::size_t{0}, tiles.size(), [&](std::size_t k) {
    std::vector<std::size_t> tileMembers(tiles[k].size());
    for (std::size_t i = 0; i < tiles[k].size(); ++i) tileMembers[i] = members[tiles[k][i]];
    fitCoordinates(p, t, c, tileMembers, tileEdges[k], u, v);
    pieceOf[k] = components(tiles[k].size(), tileEdges[k], pieceCount[k]);
  });
  std::vector<std::size_t> blockOf(members.size());
  std::size_t blocks = 0;
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    for (std::size_t i = 0; i < tiles[k].size(); ++i) blockOf[tiles[k][i]] = blocks + pieceOf[k][i];
    blocks += pieceCount[k];
  }
  std::vector<Difference> between;
  for (const auto& [a, b] : edges) {
    if (blockOf[a] == blockOf[b]) continue;
    const std::size_t i = members[a], j = members[b];
    const Eigen::Vector2d wanted = edgeOffsets(p, t, c, i, j) - Eigen::Vector2d(u[j] - u[i], v[j] - v[i]);
    between.push_back({static_cast<Eigen::Index>(blockOf[a]), static_cast<Eigen::Index>(blockOf[b]), wanted});
  }
  const auto [su, sv] = fitDifferences(static_cast<Eigen::Index>(blocks), between, "the tiles' coordinates");
  for (std::size_t a = 0; a < members.size(); ++a) {
    u[members[a]] += su[static_cast<Eigen::Index>(blockOf[a])];
    v[members[a]] += sv[static_cast<Eigen::Index>(blockOf[a])];
  }
}

// Where the fitted coordinates stretch (a doubly curved part, near a point where the reference
// direction runs along the normal), lattice neighbours can lie far apart on the surface: a segment ends
// where two consecutive waypoints are more than this many d apart.
constexpr double kMaxStretch = 1.5;

struct Cell {
  std::int64_t m, k;
  bool operator==(const Cell& o) const { return m == o.m && k == o.k; }
};
struct CellHash {
  std::size_t operator()(const Cell& c) const {
    return std::hash<std::int64_t>()(c.m * 73856093 ^ c.k * 19349663);
  }
};

struct Piece {
  std::vector<Eigen::Vector3d> points, normals;
  std::size_t row = 0;
};

using CellGrid = std::unordered_map<Cell, std::vector<std::size_t>, CellHash>;

// The discovered point a waypoint at (uq, vq) (lattice cell m, k) stands on, or none (n = u.size()).
// A waypoint stands on its nearest point within 1/4 d, or, within `gap` d, between points on both
// sides of it along the row or across it (each within d/2 of the line through it): then the surface
// runs through it. A waypoint beyond the discovered region's edge (over a hole) has points on one
// side only and is refused, however near they are.
std::size_t support(const CellGrid& grid, const std::vector<double>& u, const std::vector<double>& v,
                    double uq, double vq, std::int64_t m, std::int64_t k, double d, double gap) {
  const std::size_t none = u.size();
  std::size_t best = none;
  double bestDist = std::numeric_limits<double>::infinity();
  bool below[2] = {false, false}, above[2] = {false, false};  // [0] along u, [1] along v
  const int reach = static_cast<int>(std::ceil(gap)) + 1;
  for (int dk = -reach; dk <= reach; ++dk)
    for (int dm = -reach; dm <= reach; ++dm) {
      const auto it = grid.find({m + dm, k + dk});
      if (it == grid.end()) continue;
      for (const std::size_t i : it->second) {
        const double du = u[i] - uq, dv = v[i] - vq, dist = std::hypot(du, dv);
        if (!(dist <= gap * d)) continue;
        if (dist < bestDist || (dist == bestDist && i < best)) {
          best = i;
          bestDist = dist;
        }
        if (std::abs(dv) <= 0.5 * d) (du < 0 ? below[0] : above[0]) = true;
        if (std::abs(du) <= 0.5 * d) (dv < 0 ? below[1] : above[1]) = true;
      }
    }
  if (best == none) return none;
  if (bestDist <= 0.25 * d || (below[0] && above[0]) || (below[1] && above[1])) return best;
  return none;
}

// Where a row segment ends short of the discovered region's edge (a wall's foot, a hole's rim, the far
// side of a part whose width is no multiple of d), the discovered point on the row (within d/2 of it
// across) that lies farthest beyond the segment's end waypoint (uq, vq), by more than d/4 and at most d,
// in the direction `sign` along u; none (n = u.size()) when there is none.
std::size_t edgePoint(const CellGrid& grid, const std::vector<double>& u, const std::vector<double>& v,
                      double uq, double vq, std::int64_t m, std::int64_t k, double d, int sign) {
  const std::size_t none = u.size();
  std::size_t best = none;
  double bestBeyond = 0.25 * d;
  for (std::int64_t dk = -1; dk <= 1; ++dk)
    for (std::int64_t dm = 0; dm <= 2; ++dm) {
      const auto it = grid.find({m + sign * dm, k + dk});
      if (it == grid.end()) continue;
      for (const std::size_t i : it->second) {
        const double beyond = sign * (u[i] - uq);
        if (std::abs(v[i] - vq) > 0.5 * d || !(beyond <= d)) continue;
        if (beyond > bestBeyond || (beyond == bestBeyond && best != none && i < best)) {
          best = i;
          bestBeyond = beyond;
        }
      }
    }
  return best;
}

// One part's row segments in row order, then u order; rows numbered from `rowBase`.
std::vector<Piece> partSegments(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& n,
                                const std::vector<Eigen::Vector3d>& t, const std::vector<Eigen::Vector3d>& c,
                                const std::vector<std::size_t>& members, const std::vector<double>& u,
                                const std::vector<double>& v, double d, double gap, std::size_t rowBase,
                                std::size_t& rowsUsed) {
  double u0 = std::numeric_limits<double>::infinity(), v0 = u0;
  for (const std::size_t i : members) {
    u0 = std::min(u0, u[i]);
    v0 = std::min(v0, v[i]);
  }
  // Points hashed by their lattice cell; a waypoint looks at the cells around it.
  CellGrid grid;
  std::int64_t kMax = 0, mMax = 0;
  for (const std::size_t i : members) {
    const Cell cell{std::llround((u[i] - u0) / d), std::llround((v[i] - v0) / d)};
    grid[cell].push_back(i);
    kMax = std::max(kMax, cell.k);
    mMax = std::max(mMax, cell.m);
  }
  std::vector<Piece> pieces;
  rowsUsed = 0;
  for (std::int64_t k = 0; k <= kMax; ++k) {
    const double vq = v0 + k * d;
    Piece open;
    bool rowUsed = false;
    std::int64_t firstM = 0, lastM = 0;  // the open segment's first and last lattice columns
    // A segment's ends are carried on to the region's edge (edgePoint) before it is kept.
    auto extend = [&](std::int64_t at, int sign) {
      const std::size_t e = edgePoint(grid, u, v, u0 + at * d, vq, at, k, d, sign);
      if (e == p.size()) return;
      const Eigen::Vector3d& end = sign > 0 ? open.points.back() : open.points.front();
      if ((p[e] - end).norm() > kMaxStretch * d) return;
      if (sign > 0) {
        open.points.push_back(p[e]);
        open.normals.push_back(n[e]);
      } else {
        open.points.insert(open.points.begin(), p[e]);
        open.normals.insert(open.normals.begin(), n[e]);
      }
    };
    auto close = [&] {
      if (!open.points.empty()) {
        extend(firstM, -1);
        extend(lastM, +1);
        pieces.push_back(std::move(open));
      }
      open = Piece{};
    };
    for (std::int64_t m = 0; m <= mMax; ++m) {
      const double uq = u0 + m * d;
      const std::size_t best = support(grid, u, v, uq, vq, m, k, d, gap);
      if (best == p.size()) {
        close();
        continue;
      }
      const Eigen::Vector3d w = p[best] + (uq - u[best]) * t[best] + (vq - v[best]) * c[best];
      if (!open.points.empty() && (w - open.points.back()).norm() > kMaxStretch * d) close();
      if (open.points.empty()) {
        open.row = rowBase + rowsUsed;
        firstM = m;
      }
      lastM = m;
      open.points.push_back(w);
      open.normals.push_back(n[best]);
      rowUsed = true;
    }
    close();
    if (rowUsed) ++rowsUsed;
  }
  return pieces;
}

// Boustrophedon order: from the first piece on, the nearest unvisited end, entered there.
void order(std::vector<Piece>& pieces, RasterPath& out) {
  std::vector<char> done(pieces.size(), 0);
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  for (std::size_t step = 0; step < pieces.size(); ++step) {
    std::size_t best = 0;
    bool reverse = false;
    if (step == 0) {
      best = 0;
    } else {
      double bestDist = std::numeric_limits<double>::infinity();
      for (std::size_t s = 0; s < pieces.size(); ++s) {
        if (done[s]) continue;
        const double a = (pieces[s].points.front() - at).norm(), b = (pieces[s].points.back() - at).norm();
        if (a < bestDist) {
          best = s;
          bestDist = a;
          reverse = false;
        }
        if (b < bestDist) {
          best = s;
          bestDist = b;
          reverse = true;
        }
      }
    }
    done[best] = 1;
    Piece& piece = pieces[best];
    if (reverse) {
      std::reverse(piece.points.begin(), piece.points.end());
      std::reverse(piece.normals.begin(), piece.normals.end());
    }
    out.segments.push_back({out.points.size(), piece.points.size(), piece.row});
    out.points.insert(out.points.end(), piece.points.begin(), piece.points.end());
    out.normals.insert(out.normals.end(), piece.normals.begin(), piece.normals.end());
    at = piece.points.back();
  }
}

// RasterPath::pointsReached.
double reached(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& waypoints,
               double d) {
  if (waypoints.empty()) return 0.0;
  const PointsAdaptor adaptor{waypoints};
  KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(12));
  std::size_t near = 0;
  for (const Eigen::Vector3d& p : points) {
    std::size_t i = 0;
    double d2 = 0.0;
    tree.knnSearch(p.data(), 1, &i, &d2);
    if (d2 <= d * d) ++near;
  }
  return double(near) / double(points.size());
}

void measure(RasterPath& r, double d) {
  for (std::size_t i = 1; i < r.points.size(); ++i) {
    const double move = (r.points[i] - r.points[i - 1]).norm();
    r.length += move;
    if (move > 2.0 * d) {
      ++r.jumps;
      r.jumpLength += move;
    }
  }
  for (const RasterSegment& s : r.segments)
    for (std::size_t i = s.first + 1; i < s.first + s.count; ++i)
      r.maxRowSpacing = std::max(r.maxRowSpacing, (r.points[i] - r.points[i - 1]).norm());
}

}  // namespace

Eigen::Vector3d rasterDirection(const std::vector<Eigen::Vector3d>& points, std::string* source) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= double(std::max<std::size_t>(points.size(), 1));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& p : points) {
    cov += (p - mean) * (p - mean).transpose();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // ascending eigenvalues
  const Eigen::Vector3d ev = eig.eigenvalues();
  if (ev[1] < 0.95 * ev[2]) {
    if (source) *source = "principal axis";
    return canonical(eig.eigenvectors().col(2));
  }
  const Eigen::Vector3d extent = hi - lo;
  int axis = 0;
  while (extent[axis] < 0.95 * extent.maxCoeff()) ++axis;
  if (source) *source = "world axis";
  return Eigen::Vector3d::Unit(axis);
}

namespace {

// Row and cross directions of point i for reference `dir`; where `dir` is (nearly) along the normal, the
// Gram-Schmidt frame's x stands in, and the answer is true.
bool rowFrame(const Eigen::Vector3d& dir, const Eigen::Vector3d& n, Eigen::Vector3d& t, Eigen::Vector3d& c) {
  bool along = false;
  Eigen::Vector3d a = dir - dir.dot(n) * n;
  if (a.norm() < 0.1) {
    along = true;
    a = tangentFrame(n).x;
  }
  t = a.normalized();
  c = n.cross(t);
  return along;
}

// The raster pieces of a cloud whose points carry row and cross directions t, c, over the graph
// `edges`: each connected part parametrised on its own (fitCoordinates), its rows cut into segments.
std::vector<Piece> piecesOf(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& n,
                            const std::vector<Eigen::Vector3d>& t, const std::vector<Eigen::Vector3d>& c,
                            const std::vector<Edge>& edges, const RasterOptions& options, RasterPath& out) {
  std::size_t partCount = 0;
  const std::vector<std::size_t> part = components(points.size(), edges, partCount);
  out.parts = partCount;
  std::vector<std::vector<std::size_t>> members(partCount);
  std::vector<std::size_t> local(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    local[i] = members[part[i]].size();
    members[part[i]].push_back(i);
  }
  std::vector<std::vector<Edge>> partEdges(partCount);
  for (const auto& [i, j] : edges) partEdges[part[i]].emplace_back(local[i], local[j]);

  std::vector<double> u(points.size()), v(points.size());
  std::vector<Piece> pieces;
  for (std::size_t q = 0; q < partCount; ++q) {
    if (members[q].size() > options.fitPoints)
      fitInTiles(points, t, c, members[q], partEdges[q], options.fitPoints, u, v);
    else
      fitCoordinates(points, t, c, members[q], partEdges[q], u, v);
    std::size_t rows = 0;
    std::vector<Piece> more =
        partSegments(points, n, t, c, members[q], u, v, options.spacing, options.gapRadius, out.rows, rows);
    out.rows += rows;
    for (Piece& piece : more) pieces.push_back(std::move(piece));
  }
  return pieces;
}

// The raster of the pieces, ordered and measured.
void finish(std::vector<Piece>& pieces, const std::vector<Eigen::Vector3d>& points, double d,
            RasterPath& out) {
  order(pieces, out);
  measure(out, d);
  out.pointsReached = reached(points, out.points, d);
}

// Cube-face charts: a point's chart is the world axis its normal lies nearest, with the normal's sign
// (0: +x, 1: -x, 2: +y, ...). Every normal of a chart lies within 54.7 degrees of its axis, so no chart
// closes round a pipe or a sphere and none holds a point where its row direction runs along the normal:
// the row direction of the chart of axis e is the reference projected off e (normalised), or, where the
// reference lies within 30 degrees of e, the first world axis normal to e; it makes at least 35 degrees
// with every normal of the chart.
int chartOf(const Eigen::Vector3d& n) {
  Eigen::Index k = 0;
  n.cwiseAbs().maxCoeff(&k);
  return 2 * static_cast<int>(k) + (n[k] < 0.0 ? 1 : 0);
}
Eigen::Vector3d chartDirection(int chart, const Eigen::Vector3d& reference) {
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(chart / 2);
  const Eigen::Vector3d off = reference - reference.dot(e) * e;
  if (off.norm() >= 0.5) return off.normalized();
  return Eigen::Vector3d::Unit(chart / 2 == 0 ? 1 : 0);
}

}  // namespace

RasterPath rasterPath(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                      const RasterOptions& options) {
  validate(options);
  if (points.empty()) throw InputError("raster: the scan has no points");
  if (normals.size() != points.size())
    throw InputError("raster: " + std::to_string(points.size()) + " points but " +
                     std::to_string(normals.size()) + " normals");
  std::vector<Eigen::Vector3d> n(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite() || !normals[i].allFinite() || !(normals[i].norm() > 1e-9))
      throw InputError("raster: point " + std::to_string(i) + " has a non-finite position or a zero normal");
    n[i] = normals[i].normalized();
  }
  const double d = options.spacing;
  RasterPath out;
  out.direction = options.prefer ? Eigen::Vector3d(options.prefer->normalized())
                                 : rasterDirection(points, &out.directionSource);
  if (options.prefer) out.directionSource = "prefer";

  // One chart per connected part: every point's rows along the reference.
  std::vector<Eigen::Vector3d> t(points.size()), c(points.size());
  std::size_t along = 0;
  for (std::size_t i = 0; i < points.size(); ++i) along += rowFrame(out.direction, n[i], t[i], c[i]) ? 1 : 0;
  if (options.prefer && along == points.size())
    throw ParameterError("prefer", "lies along the surface normal at every point: no row direction");
  const std::vector<Edge> edges = neighbourGraph(points, options.neighbours, options.linkRadius * d);
  std::vector<Piece> pieces = piecesOf(points, n, t, c, edges, options, out);
  finish(pieces, points, d, out);
  out.charts = out.parts;
  if (out.pointsReached == 1.0) return out;

  // Some points not reached (one chart per part tore, or left a strip beside a stretch): the cube-face
  // charts, each part of each chart parametrised on its own, kept when they reach more of the points.
  RasterPath charts;
  charts.direction = out.direction;
  charts.directionSource = out.directionSource;
  std::vector<int> chart(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    chart[i] = chartOf(n[i]);
    rowFrame(chartDirection(chart[i], out.direction), n[i], t[i], c[i]);
  }
  std::vector<Edge> within;
  for (const Edge& e : edges)
    if (chart[e.first] == chart[e.second]) within.push_back(e);
  pieces = piecesOf(points, n, t, c, within, options, charts);
  finish(pieces, points, d, charts);
  charts.charts = charts.parts;
  charts.parts = out.parts;
  return charts.pointsReached > out.pointsReached ? charts : out;
}

}  // namespace csfa
