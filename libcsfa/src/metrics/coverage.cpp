#include "csfa/metrics/coverage.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "csfa/error.h"
#include "csfa/mesh/sample.h"
#include "metrics/internal/point_kd_tree.h"

namespace csfa {

void validate(const CoverageOptions& o) {
  // The same ranges as `csfa scan` (the planner's step, the sensor's beam radius as the rim band).
  if (!(o.step > 0.0 && o.step <= 1000.0))
    throw ParameterError("step", "must be in (0, 1000] mm, got " + formatNumber(o.step));
  if (!(o.rimBand >= 0.0 && o.rimBand <= 100.0))
    throw ParameterError("rim_band", "must be in [0, 100] mm, got " + formatNumber(o.rimBand));
  if (o.samples != 0 && o.samples < 1000)
    throw ParameterError("samples", "must be 0 (4 per d^2) or at least 1000, got " +
                                        std::to_string(o.samples) +
                                        ": fewer cannot measure coverage to 0.1 %");
  if (o.samples > 20'000'000) throw ParameterError("samples", "must be at most 2e7");
}

namespace {

// nanoflann k-d tree over double points (no float rounding: the nearest point is the exact nearest).
// Queries are independent, so they run in parallel blocks; each answer depends only on its query.
using internal::KdTree;
using internal::PointsAdaptor;

// Built in the constructor (nanoflann 1.4 builds the index there); not movable, so kept in place.
// Leaves of up to 24 points: at 10^7 points a build and 4e6 seeded queries take 10 % less time than
// with 12 (the answers are exact either way).
struct Tree {
  explicit Tree(const PointsAdaptor& adaptor)
      : index(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(24)) {}
  KdTree index;
};

// Spreads the low 21 bits of x to every third bit (Morton interleave).
std::uint64_t spread(std::uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

// Query indices in Morton order of a 2^7-per-axis grid over their box (a stable counting sort, O(n)):
// consecutive queries then walk the same k-d tree branches, which keeps the tree in cache (ground-truth
// samples arrive in random order; 3x faster at 1e7 samples). Only the order of evaluation changes;
// every answer is computed exactly as before.
std::vector<std::uint32_t> spatialOrder(const std::vector<Eigen::Vector3d>& queries) {
  constexpr int kBits = 7;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& q : queries)
    if (q.allFinite()) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  const Eigen::Vector3d scale = (double((1 << kBits) - 1) / (hi - lo).array().max(1e-300)).matrix();
  std::vector<std::uint32_t> cell(queries.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queries.size(), 1 << 14),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        std::uint64_t key = 0;
                        if (queries[i].allFinite()) {
                          const Eigen::Vector3d c = (queries[i] - lo).cwiseProduct(scale);
                          key = spread(std::uint64_t(c.x())) << 2 | spread(std::uint64_t(c.y())) << 1 |
                                spread(std::uint64_t(c.z()));
                        }
                        cell[i] = static_cast<std::uint32_t>(key);
                      }
                    });
  std::vector<std::uint32_t> start(std::size_t{1} << (3 * kBits), 0);
  for (std::uint32_t c : cell) ++start[c];
  std::uint32_t sum = 0;
  for (std::uint32_t& s : start) {
    const std::uint32_t n = s;
    s = sum;
    sum += n;
  }
  std::vector<std::uint32_t> order(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) order[start[cell[i]]++] = static_cast<std::uint32_t>(i);
  return order;
}

// f(i) for every query index i, in parallel blocks.
template <class F>
void forEachQuery(const std::vector<Eigen::Vector3d>& queries, F&& f) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queries.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
                    });
}

double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Nearest-point result for nanoflann seeded with a known point: the search prunes against its distance
// from the start instead of from infinity. The nearest point is still exact (a seed is a real point, so
// its distance bounds the nearest one's).
struct SeededNearest {
  double best;
  std::size_t index;
  std::size_t size() const { return 1; }
  bool full() const { return true; }
  double worstDist() const { return best; }
  bool addPoint(double d, std::size_t i) {
    if (d < best) {
      best = d;
      index = i;
    }
    return true;
  }
};

// Squared distance summed as nanoflann's L2_Simple_Adaptor does (dimension order 0, 1, 2).
double sqrDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  double d = 0.0;
  for (int k = 0; k < 3; ++k) d += (a[k] - b[k]) * (a[k] - b[k]);
  return d;
}

}  // namespace

std::vector<double> nearestNeighbourDistances(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> out(points.size(), std::numeric_limits<double>::infinity());
  if (points.size() < 2) return out;
  const PointsAdaptor adaptor{points};
  const Tree t(adaptor);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        std::size_t index[2] = {0, 0};
                        double squared[2] = {0.0, 0.0};
                        t.index.knnSearch(points[i].data(), 2, index, squared);
                        // The nearest is the point itself unless a duplicate ties with it; either way
                        // the second is the answer.
                        out[i] = std::sqrt(squared[1]);
                      }
                    });
  return out;
}

namespace {
// nearestDistances() with the tree over `points` already built.
std::vector<double> nearestDistances(const Tree& t, const std::vector<Eigen::Vector3d>& points,
                                     const std::vector<Eigen::Vector3d>& queries) {
  std::vector<double> out(queries.size(), std::numeric_limits<double>::infinity());
  if (points.empty() || queries.empty()) return out;
  const KdTree& tree = t.index;
  if (queries.size() >= (std::size_t{1} << 32)) throw InputError("more than 2^32 queries");
  const std::vector<std::uint32_t> order = spatialOrder(queries);
  // Queries in spatial order; each is seeded with the previous query's nearest point (usually nearly
  // as close), which prunes most of the tree.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, order.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      std::size_t seed = std::numeric_limits<std::size_t>::max();
                      for (std::size_t j = r.begin(); j != r.end(); ++j) {
                        const std::size_t i = order[j];
                        SeededNearest result{std::numeric_limits<double>::infinity(), 0};
                        if (seed != std::numeric_limits<std::size_t>::max())
                          result = {sqrDistance(points[seed], queries[i]), seed};
                        tree.findNeighbors(result, queries[i].data(), nanoflann::SearchParams());
                        seed = result.index;
                        out[i] = (points[result.index] - queries[i]).norm();
                      }
                    });
  return out;
}
}  // namespace

std::vector<double> nearestDistances(const std::vector<Eigen::Vector3d>& points,
                                     const std::vector<Eigen::Vector3d>& queries) {
  if (points.empty() || queries.empty())
    return std::vector<double>(queries.size(), std::numeric_limits<double>::infinity());
  const PointsAdaptor adaptor{points};
  const Tree t(adaptor);
  return nearestDistances(t, points, queries);
}

std::vector<double> distancesToBoundary(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& queries,
                                        double maxDistance) {
  std::vector<double> out(queries.size(), std::numeric_limits<double>::infinity());
  const auto edges = boundaryEdges(mesh);
  if (edges.empty() || queries.empty()) return out;
  // Points along the edges every h mm, each remembering its edge; any edge within maxDistance of a query
  // has a sample within maxDistance + h/2, and the exact segment distance is then taken over those.
  double longest = 0.0;
  for (const auto& e : edges) longest = std::max(longest, (mesh.vertices[e[1]] - mesh.vertices[e[0]]).norm());
  const double h = std::max(longest / 64.0, std::max(maxDistance, 1e-3) / 4.0);
  std::vector<Eigen::Vector3d> samples;
  std::vector<std::size_t> owner;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const Eigen::Vector3d& a = mesh.vertices[edges[k][0]];
    const Eigen::Vector3d& b = mesh.vertices[edges[k][1]];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / h)));
    for (int i = 0; i <= n; ++i) {
      samples.push_back(a + (b - a) * (double(i) / n));
      owner.push_back(k);
    }
  }
  const PointsAdaptor adaptor{samples};
  const Tree t(adaptor);
  const KdTree& tree = t.index;
  const double radius = maxDistance + h;
  forEachQuery(queries, [&](std::size_t i) {
    static thread_local std::vector<std::pair<std::size_t, double>> found;
    found.clear();
    nanoflann::SearchParams params;
    params.sorted = false;
    if (tree.radiusSearch(queries[i].data(), radius * radius, found, params) == 0) return;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [j, d2] : found) {
      const auto& e = edges[owner[j]];
      best = std::min(best, segmentDistance(queries[i], mesh.vertices[e[0]], mesh.vertices[e[1]]));
    }
    out[i] = best;
  });
  return out;
}

GroundTruth makeGroundTruth(const TriangleMesh& mesh, const CoverageOptions& options) {
  validate(options);
  if (mesh.faces.empty()) throw InputError("coverage: the mesh has no faces");
  GroundTruth t;
  t.options = options;
  t.area = surfaceArea(mesh);
  std::size_t count = options.samples;
  if (count == 0)
    count = std::clamp<std::size_t>(static_cast<std::size_t>(4.0 * t.area / (options.step * options.step)),
                                    20'000, 4'000'000);
  t.samples = sampleSurface(mesh, {.count = count, .seed = options.seed, .normals = false}).points;
  const std::vector<double> rim = distancesToBoundary(mesh, t.samples, options.rimBand);
  t.rim.resize(rim.size());
  for (std::size_t i = 0; i < rim.size(); ++i) t.rim[i] = rim[i] < options.rimBand;
  return t;
}

namespace {
// The coverage figures from each sample's distance to the nearest point.
CoverageReport summarise(const GroundTruth& truth, const std::vector<Eigen::Vector3d>& points,
                         const std::vector<double>& gap) {
  const double d = truth.options.step;
  const double raster = d / std::sqrt(2.0);
  CoverageReport r;
  r.area = truth.area;
  r.points = points.size();
  r.overSampling = double(points.size()) * d * d / truth.area;
  r.samples = truth.samples.size();
  std::size_t covered = 0, coveredInner = 0, rasterInner = 0;
  for (std::size_t i = 0; i < truth.samples.size(); ++i) {
    const bool isCovered = gap[i] <= d;
    covered += isCovered;
    r.largestGapRaw = std::max(r.largestGapRaw, gap[i]);
    if (truth.rim[i]) {
      ++r.rimSamples;
      continue;
    }
    coveredInner += isCovered;
    rasterInner += gap[i] <= raster;
    r.largestGap = std::max(r.largestGap, gap[i]);
  }
  r.rawCoverage = r.samples > 0 ? double(covered) / double(r.samples) : 0.0;
  const std::size_t inner = r.effectiveSamples();
  r.coverage = inner > 0 ? double(coveredInner) / double(inner) : 0.0;
  r.rasterCoverage = inner > 0 ? double(rasterInner) / double(inner) : 0.0;
  return r;
}
}  // namespace

CoverageReport evaluateCoverage(const GroundTruth& truth, const std::vector<Eigen::Vector3d>& points) {
  return summarise(truth, points, nearestDistances(points, truth.samples));
}

CoverageReport evaluateCoverage(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                                const CoverageOptions& options) {
  validate(options);
  if (points.empty()) return evaluateCoverage(makeGroundTruth(mesh, options), points);
  // The samples are drawn in one sequence and nanoflann builds its tree on one thread: the two run
  // side by side (the rim distances of the samples use the other threads meanwhile). The answers are
  // those of evaluateCoverage(makeGroundTruth(mesh, options), points).
  const PointsAdaptor adaptor{points};
  std::optional<Tree> tree;
  GroundTruth truth;
  tbb::parallel_invoke([&] { truth = makeGroundTruth(mesh, options); }, [&] { tree.emplace(adaptor); });
  return summarise(truth, points, nearestDistances(*tree, points, truth.samples));
}

}  // namespace csfa
