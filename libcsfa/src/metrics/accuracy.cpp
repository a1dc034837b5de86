#include "csfa/metrics/accuracy.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "csfa/error.h"

namespace csfa {

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Triangles = std::vector<Kernel::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Kernel::Point_3 toCgal(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }
}  // namespace

ErrorStats summarize(std::vector<double> values) {
  ErrorStats s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(values.size())));
  s.p99 = values[std::max<std::size_t>(rank, 1) - 1];
  s.max = values.back();
  return s;
}

AccuracyReport evaluateAccuracy(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                                const std::vector<Eigen::Vector3d>& normals) {
  if (mesh.faces.empty()) throw InputError("accuracy: the mesh has no faces");
  if (!normals.empty() && normals.size() != points.size())
    throw InputError("accuracy: " + std::to_string(normals.size()) + " normals for " +
                     std::to_string(points.size()) + " points");
  Triangles triangles;
  triangles.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces)
    triangles.emplace_back(toCgal(mesh.vertices[f[0]]), toCgal(mesh.vertices[f[1]]),
                           toCgal(mesh.vertices[f[2]]));
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();

  std::vector<double> distance(points.size()), angle(normals.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 1024), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const auto [closest, primitive] = tree.closest_point_and_primitive(toCgal(points[i]));
      const Eigen::Vector3d c(closest.x(), closest.y(), closest.z());
      distance[i] = (points[i] - c).norm();
      if (normals.empty()) continue;
      const auto face = static_cast<std::size_t>(primitive - triangles.cbegin());
      const Eigen::Vector3d n = normals[i].normalized(), truth = faceNormal(mesh, face);
      // atan2 keeps small angles exact where acos of a dot product near 1 loses them.
      angle[i] = std::atan2(n.cross(truth).norm(), n.dot(truth)) * 180.0 / std::numbers::pi;
    }
  });
  return AccuracyReport{summarize(std::move(distance)), summarize(std::move(angle))};
}

}  // namespace csfa
