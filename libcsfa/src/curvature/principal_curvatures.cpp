#include "csfa/curvature/principal_curvatures.h"

#include <CGAL/Eigen_svd.h>
#include <CGAL/Monge_via_jet_fitting.h>
#include <CGAL/Simple_cartesian.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <string>
#include <utility>

#include "csfa/error.h"
#include "csfa/geometry/tangent_frame.h"
#include "csfa/planner/leaf_width.h"

namespace csfa {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using MongeFit = CGAL::Monge_via_jet_fitting<Kernel, Kernel, CGAL::Eigen_svd>;

std::size_t jetCoefficients(int degree) { return static_cast<std::size_t>((degree + 1) * (degree + 2) / 2); }

// Vertex adjacency in compressed rows: the neighbours of v are targets[offsets[v] .. offsets[v+1]),
// with the edge lengths beside them. Each undirected edge appears once per direction.
struct Adjacency {
  std::vector<std::size_t> offsets;
  std::vector<std::uint32_t> targets;
  std::vector<double> lengths;
  double meanEdge = 0.0;
};

Adjacency buildAdjacency(const TriangleMesh& mesh) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> half;
  half.reserve(mesh.faces.size() * 6);
  for (const auto& f : mesh.faces)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = f[e], b = f[(e + 1) % 3];
      half.emplace_back(a, b);
      half.emplace_back(b, a);
    }
  std::sort(half.begin(), half.end());
  half.erase(std::unique(half.begin(), half.end()), half.end());
  Adjacency adj;
  const std::size_t nv = mesh.vertices.size();
  adj.offsets.assign(nv + 1, 0);
  for (const auto& h : half) ++adj.offsets[h.first + 1];
  std::partial_sum(adj.offsets.begin(), adj.offsets.end(), adj.offsets.begin());
  adj.targets.resize(half.size());
  adj.lengths.resize(half.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < half.size(); ++i) {
    adj.targets[i] = half[i].second;
    adj.lengths[i] = (mesh.vertices[half[i].first] - mesh.vertices[half[i].second]).norm();
    sum += adj.lengths[i];
  }
  adj.meanEdge = half.empty() ? 0.0 : sum / static_cast<double>(half.size());
  return adj;
}

// Dijkstra over mesh edges from `source`, stopping at `radius` (edge paths overestimate the geodesic
// distance by a few percent on a regular tessellation, which only makes the neighbourhood slightly
// smaller). `dist` is scratch of size V filled with +inf on entry and restored on exit. The source comes
// first in `out` (CGAL's jet fitting computes the differential quantities at the first point).
class BoundedDijkstra {
 public:
  explicit BoundedDijkstra(std::size_t vertices) : dist_(vertices, std::numeric_limits<double>::infinity()) {}

  void run(const Adjacency& adj, std::uint32_t source, double radius, std::vector<std::uint32_t>& out) {
    out.clear();
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    dist_[source] = 0.0;
    touched_.push_back(source);
    queue.emplace(0.0, source);
    while (!queue.empty()) {
      const auto [d, v] = queue.top();
      queue.pop();
      if (d > dist_[v]) continue;
      out.push_back(v);
      for (std::size_t i = adj.offsets[v]; i < adj.offsets[v + 1]; ++i) {
        const std::uint32_t w = adj.targets[i];
        const double nd = d + adj.lengths[i];
        if (nd <= radius && nd < dist_[w]) {
          if (std::isinf(dist_[w])) touched_.push_back(w);
          dist_[w] = nd;
          queue.emplace(nd, w);
        }
      }
    }
    for (const std::uint32_t v : touched_) dist_[v] = std::numeric_limits<double>::infinity();
    touched_.clear();
  }

 private:
  std::vector<double> dist_;
  std::vector<std::uint32_t> touched_;
};

void validate(const PrincipalCurvatureOptions& o) {
  if (o.radius && !(std::isfinite(*o.radius) && *o.radius > 0.0))
    throw ParameterError("curvature radius must be a finite number > 0 mm");
  if (!(std::isfinite(o.radiusFactor) && o.radiusFactor > 0.0))
    throw ParameterError("curvature radiusFactor must be a finite number > 0");
  if (o.jetDegree < 2 || o.jetDegree > 4) throw ParameterError("curvature jetDegree must be in [2, 4]");
  if (o.maxGrowth < 0 || o.maxGrowth > 20) throw ParameterError("curvature maxGrowth must be in [0, 20]");
}

Kernel::Vector_3 toCgal(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d fromCgal(const Kernel::Vector_3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

double PrincipalCurvatures::maxAbs(std::size_t v) const { return std::max(std::abs(k1[v]), std::abs(k2[v])); }

namespace {

// Area-weighted vertex normals (sensor side: the faces' orientation) and one third of each adjacent
// face's area per vertex.
void vertexNormalsAndAreas(const TriangleMesh& mesh, PrincipalCurvatures& out) {
  const std::size_t nv = mesh.vertices.size();
  out.k1.resize(nv);
  out.k2.resize(nv);
  out.d1.resize(nv);
  out.d2.resize(nv);
  out.normals.assign(nv, Eigen::Vector3d::Zero());
  out.vertexArea.assign(nv, 0.0);
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d cross = (mesh.vertices[f[1]] - a).cross(mesh.vertices[f[2]] - a);  // 2 area * n
    for (const std::uint32_t v : f) {
      out.normals[v] += cross;
      out.vertexArea[v] += cross.norm() / 6.0;
    }
  }
  for (std::size_t v = 0; v < nv; ++v) {
    const double len = out.normals[v].norm();
    if (!(len > 0.0))
      throw InputError("curvature: vertex " + std::to_string(v) + " has no non-degenerate face");
    out.normals[v] /= len;
  }
}

// Whether every vertex of `ring` lies on the plane through vertex v normal to its normal, to rounding:
// a flat part whose coarse triangulation leaves the jet too few vertices (CAD exports triangulate a flat
// face with its corners alone). Its curvature is 0, with no fit.
bool flatRing(const TriangleMesh& mesh, const std::vector<std::uint32_t>& ring, std::size_t v,
              const Eigen::Vector3d& normal) {
  const Eigen::Vector3d& p = mesh.vertices[v];
  double extent = 0.0, height = 0.0;
  for (const std::uint32_t w : ring) {
    const Eigen::Vector3d d = mesh.vertices[w] - p;
    extent = std::max(extent, d.norm());
    height = std::max(height, std::abs(normal.dot(d)));
  }
  return height <= 1e-9 * extent;
}

// The degree-`jetDegree` Monge fit over `ring` at vertex v: k1 >= k2 and their directions.
template <class Points>
void fitVertex(const Points& points, std::size_t v, int jetDegree, PrincipalCurvatures& out) {
  MongeFit fit;
  MongeFit::Monge_form form = fit(points.begin(), points.end(), static_cast<std::size_t>(jetDegree), 2);
  form.comply_wrt_given_normal(toCgal(out.normals[v]));
  // CGAL: height along its (now sensor-side) normal is +(k u^2)/2, i.e. positive bends towards the
  // sensor. Ours is the opposite (positive = convex seen by the sensor), which also swaps the order.
  out.k1[v] = -form.principal_curvatures(1);
  out.k2[v] = -form.principal_curvatures(0);
  out.d1[v] = fromCgal(form.minimal_principal_direction()).normalized();
  out.d2[v] = fromCgal(form.maximal_principal_direction()).normalized();
}

}  // namespace

PrincipalCurvatures principalCurvatures(const TriangleMesh& mesh, const PrincipalCurvatureOptions& o) {
  validate(o);
  if (mesh.faces.empty() || mesh.vertices.empty()) throw InputError("curvature: the mesh has no faces");
  const std::size_t nv = mesh.vertices.size();
  const std::size_t coefficients = jetCoefficients(o.jetDegree);
  const std::size_t minPoints = std::max(coefficients, o.minPoints == 0 ? 2 * coefficients : o.minPoints);
  PrincipalCurvatures out;
  vertexNormalsAndAreas(mesh, out);

  const Adjacency adj = buildAdjacency(mesh);
  out.meanEdge = adj.meanEdge;
  out.radius = o.radius ? *o.radius : o.radiusFactor * adj.meanEdge;

  std::vector<std::size_t> used(nv, 0);
  std::vector<std::uint8_t> grew(nv, 0), flat(nv, 0);
  struct Scratch {
    BoundedDijkstra dijkstra;
    std::vector<std::uint32_t> ring;
    std::vector<Kernel::Point_3> points;
  };
  tbb::enumerable_thread_specific<Scratch> scratch([nv] { return Scratch{BoundedDijkstra(nv), {}, {}}; });
  // Each vertex is independent and writes only its own slots: the result does not depend on threading.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      Scratch& s = scratch.local();
                      for (std::size_t v = range.begin(); v != range.end(); ++v) {
                        double radius = out.radius;
                        s.dijkstra.run(adj, static_cast<std::uint32_t>(v), radius, s.ring);
                        for (int g = 0; g < o.maxGrowth && s.ring.size() < minPoints; ++g) {
                          radius *= 1.5;
                          s.dijkstra.run(adj, static_cast<std::uint32_t>(v), radius, s.ring);
                          grew[v] = 1;
                        }
                        used[v] = s.ring.size();
                        if (s.ring.size() < minPoints) {
                          if (!flatRing(mesh, s.ring, v, out.normals[v])) continue;  // reported below
                          const TangentFrame f = tangentFrame(out.normals[v]);
                          out.k1[v] = out.k2[v] = 0.0;
                          out.d1[v] = f.x;
                          out.d2[v] = f.y;
                          flat[v] = 1;
                          continue;
                        }
                        s.points.clear();
                        for (const std::uint32_t w : s.ring) {
                          const Eigen::Vector3d& p = mesh.vertices[w];
                          s.points.emplace_back(p.x(), p.y(), p.z());
                        }
                        fitVertex(s.points, v, o.jetDegree, out);
                      }
                    });
  for (std::size_t v = 0; v < nv; ++v)
    if (used[v] < minPoints && !flat[v])
      throw InputError("curvature: vertex " + std::to_string(v) + " reaches only " + std::to_string(used[v]) +
                       " vertices within " + std::to_string(out.radius * std::pow(1.5, o.maxGrowth)) +
                       " mm (the degree-" + std::to_string(o.jetDegree) + " jet needs " +
                       std::to_string(minPoints) +
                       "), not all in one plane: a tiny stray component (remove it) or a curved part "
                       "meshed too coarsely for the fit (refine it, or give the curvature: --kappa)");
  out.grown = static_cast<std::size_t>(std::count(grew.begin(), grew.end(), 1));
  out.minNeighbourhood = *std::min_element(used.begin(), used.end());
  out.maxNeighbourhood = *std::max_element(used.begin(), used.end());
  return out;
}

double weightedQuantile(const std::vector<double>& values, const std::vector<double>& weights, double q) {
  if (!(q >= 0.0 && q <= 1.0)) throw ParameterError("quantile must be in [0, 1]");
  if (values.empty() || values.size() != weights.size())
    throw ParameterError("quantile: need as many weights as values, and at least one");
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return values[a] < values[b] || (values[a] == values[b] && a < b);
  });
  double total = 0.0;
  for (const double w : weights) {
    if (!(w >= 0.0) || !std::isfinite(w)) throw ParameterError("quantile: weights must be finite and >= 0");
    total += w;
  }
  if (!(total > 0.0)) throw ParameterError("quantile: the weights sum to zero");
  double cumulative = 0.0;
  for (const std::size_t i : order) {
    cumulative += weights[i];
    if (cumulative >= q * total) return values[i];
  }
  return values[order.back()];  // rounding left the last bit of weight short of q * total
}

CurvatureSummary summarizeCurvature(const PrincipalCurvatures& c, const CurvatureSummaryOptions& o) {
  if (!(o.robustQuantile >= 0.0 && o.robustQuantile <= 1.0))
    throw ParameterError("curvature robust quantile must be in [0, 1]");
  if (o.bins < 1 || o.bins > 10000) throw ParameterError("curvature histogram bins must be in [1, 10000]");
  if (o.step && !(std::isfinite(*o.step) && *o.step > 0.0)) throw ParameterError("--step must be > 0 mm");
  if (c.k1.empty()) throw ParameterError("curvature summary of an empty mesh");
  CurvatureSummary s;
  const std::size_t n = c.k1.size();
  s.vertices = n;
  std::vector<double> mag(n);
  s.maxK1 = -std::numeric_limits<double>::infinity();
  s.minK2 = std::numeric_limits<double>::infinity();
  for (std::size_t v = 0; v < n; ++v) {
    mag[v] = c.maxAbs(v);
    s.maxAbs = std::max(s.maxAbs, mag[v]);
    s.maxK1 = std::max(s.maxK1, c.k1[v]);
    s.minK2 = std::min(s.minK2, c.k2[v]);
    s.area += c.vertexArea[v];
  }
  for (const double q : o.quantiles) s.quantiles.push_back({q, weightedQuantile(mag, c.vertexArea, q)});
  s.robustQuantile = o.robustQuantile;
  s.robustMax = weightedQuantile(mag, c.vertexArea, o.robustQuantile);

  const double top = s.maxAbs > 0.0 ? s.maxAbs : 1.0;
  s.binEdges.resize(o.bins + 1);
  for (int b = 0; b <= o.bins; ++b) s.binEdges[b] = top * b / o.bins;
  s.binCounts.assign(o.bins, 0);
  s.binAreas.assign(o.bins, 0.0);
  for (std::size_t v = 0; v < n; ++v) {
    const int b = std::min(o.bins - 1, static_cast<int>(mag[v] / top * o.bins));
    ++s.binCounts[b];
    s.binAreas[b] += c.vertexArea[v];
  }

  s.maxStep = maxStepForCurvature(s.robustMax);
  s.step = o.step;
  if (o.step && *o.step < s.maxStep) s.leafWidth = leafWidthForCurvature(*o.step, s.robustMax);
  return s;
}

}  // namespace csfa
