#include "view_metrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

namespace csfa::cli {
namespace {

using Cell = std::array<long, 3>;

// Faces grouped by grid cell, each group a small mesh of its own so that closestPoint can run on it.
struct FaceGrid {
  double cell = 1.0;  // mm
  Eigen::Vector3d origin;
  std::map<Cell, TriangleMesh> buckets;

  Cell cellOf(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d c = ((p - origin) / cell).array().floor();
    return {static_cast<long>(c.x()), static_cast<long>(c.y()), static_cast<long>(c.z())};
  }
};

// Cell size: about 64 cells along the longest box edge, so that a cell holds few faces of a typical
// part while a face rarely spans more than a handful of cells.
FaceGrid bucketFaces(const TriangleMesh& mesh) {
  FaceGrid grid;
  const Aabb box = boundingBox(mesh);
  grid.origin = box.min;
  grid.cell = std::max((box.max - box.min).maxCoeff() / 64.0, 1e-6);
  for (const auto& f : mesh.faces) {
    Eigen::Vector3d lo = mesh.vertices[f[0]], hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.vertices[f[k]]);
      hi = hi.cwiseMax(mesh.vertices[f[k]]);
    }
    const Cell a = grid.cellOf(lo), b = grid.cellOf(hi);
    for (long x = a[0]; x <= b[0]; ++x)
      for (long y = a[1]; y <= b[1]; ++y)
        for (long z = a[2]; z <= b[2]; ++z) {
          TriangleMesh& bucket = grid.buckets[{x, y, z}];
          const auto base = static_cast<std::uint32_t>(bucket.vertices.size());
          for (int k = 0; k < 3; ++k) bucket.vertices.push_back(mesh.vertices[f[k]]);
          bucket.faces.push_back({base, base + 1, base + 2});
        }
  }
  return grid;
}

}  // namespace

MeshProximity proximityToMesh(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& points) {
  const FaceGrid grid = bucketFaces(mesh);
  MeshProximity out;
  for (const auto& p : points) {
    const Cell c = grid.cellOf(p);
    std::optional<ClosestPoint> best;
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto it = grid.buckets.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.buckets.end()) continue;
          const ClosestPoint near = closestPoint(it->second, p);
          if (!best || near.distance < best->distance) best = near;
        }
    // Any face nearer than one cell overlaps the 27 cells around the query, so `best` is exact then.
    if (!best || best->distance > grid.cell) best = closestPoint(mesh, p);
    out.distance.push_back(best->distance);
    out.normal.push_back(best->normal);
  }
  return out;
}

}  // namespace csfa::cli
