#include "csfa/curvature/normal_curvatures.h"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

#include "csfa/error.h"
#include "csfa/geometry/tangent_frame.h"

namespace csfa {

namespace {

// Points bucketed in cubes of edge `cell`; a radius query with radius <= cell visits 27 cubes.
class HashGrid {
 public:
  HashGrid(const std::vector<Eigen::Vector3d>& points, double cell) : points_(points), cell_(cell) {
    for (std::size_t i = 0; i < points.size(); ++i)
      cells_[key(points[i])].push_back(static_cast<std::uint32_t>(i));
  }

  template <class F>
  void forEachWithin(const Eigen::Vector3d& p, double radius, F&& f) const {
    const Eigen::Vector3i c = index(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(pack(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const std::uint32_t j : it->second)
            if ((points_[j] - p).squaredNorm() <= radius * radius) f(j);
        }
  }

 private:
  Eigen::Vector3i index(const Eigen::Vector3d& p) const { return (p / cell_).array().floor().cast<int>(); }
  static std::uint64_t pack(const Eigen::Vector3i& c) {
    auto u = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v) & 0x1fffffu); };
    return u(c.x()) | (u(c.y()) << 21) | (u(c.z()) << 42);
  }
  std::uint64_t key(const Eigen::Vector3d& p) const { return pack(index(p)); }

  const std::vector<Eigen::Vector3d>& points_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace

NormalCurvatures curvaturesFromNormals(const std::vector<Eigen::Vector3d>& points,
                                       const std::vector<Eigen::Vector3d>& normals,
                                       const NormalCurvatureOptions& o) {
  if (!(std::isfinite(o.radius) && o.radius > 0.0))
    throw ParameterError("normal curvature radius must be > 0 mm");
  if (o.minNeighbours < 2) throw ParameterError("normal curvature minNeighbours must be >= 2");
  if (points.size() != normals.size())
    throw ParameterError("normal curvature: as many normals as points needed");
  const std::size_t n = points.size();
  NormalCurvatures out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.k1.assign(n, nan);
  out.k2.assign(n, nan);
  out.neighbours.assign(n, 0);
  if (n == 0) return out;
  const HashGrid grid(points, o.radius);
  // Each point writes only its own slots and sums its neighbours in grid order: thread-independent.
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    const Eigen::Vector3d& ni = normals[i];
    if (!(ni.norm() > 0.0) || !ni.allFinite()) return;
    const TangentFrame f = tangentFrame(ni);
    // Unknowns s = (S11, S12, S22); rows (a1, a2, 0) . s = b1 and (0, a1, a2) . s = b2.
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    Eigen::Matrix2d spread = Eigen::Matrix2d::Zero();  // tangential scatter of the neighbours
    std::size_t count = 0;
    grid.forEachWithin(points[i], o.radius, [&](std::uint32_t j) {
      if (j == i) return;
      const Eigen::Vector3d dp = points[j] - points[i], dn = normals[j].normalized() - ni.normalized();
      const double a1 = dp.dot(f.x), a2 = dp.dot(f.y), b1 = dn.dot(f.x), b2 = dn.dot(f.y);
      const Eigen::Vector3d r1(a1, a2, 0.0), r2(0.0, a1, a2);
      ata += r1 * r1.transpose() + r2 * r2.transpose();
      spread += Eigen::Vector2d(a1, a2) * Eigen::Vector2d(a1, a2).transpose();
      atb += r1 * b1 + r2 * b2;
      ++count;
    });
    out.neighbours[i] = count;
    if (count < o.minNeighbours) return;
    // Neighbours along one line (a scan row) determine S only along that line: no estimate.
    const Eigen::Vector2d spreadAxes =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(spread, Eigen::EigenvaluesOnly).eigenvalues();
    if (!(spreadAxes(0) > 0.01 * spreadAxes(1))) return;
    const Eigen::Vector3d s = ata.ldlt().solve(atb);
    if (!s.allFinite()) return;
    Eigen::Matrix2d S;
    S << s(0), s(1), s(1), s(2);
    const Eigen::Vector2d k =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(S, Eigen::EigenvaluesOnly).eigenvalues();
    out.k1[i] = k(1);  // ascending order
    out.k2[i] = k(0);
  });
  out.estimated = static_cast<std::size_t>(
      std::count_if(out.k1.begin(), out.k1.end(), [](double v) { return !std::isnan(v); }));
  return out;
}

double normalCurvatureQuantile(const NormalCurvatures& c, double q) {
  if (!(q >= 0.0 && q <= 1.0)) throw ParameterError("quantile must be in [0, 1]");
  std::vector<double> mag;
  mag.reserve(c.k1.size());
  for (std::size_t i = 0; i < c.k1.size(); ++i)
    if (!std::isnan(c.k1[i])) mag.push_back(std::max(std::abs(c.k1[i]), std::abs(c.k2[i])));
  if (mag.empty()) return 0.0;
  const std::size_t rank =
      std::min(mag.size() - 1, static_cast<std::size_t>(std::ceil(q * mag.size())) - (q > 0 ? 1 : 0));
  std::nth_element(mag.begin(), mag.begin() + static_cast<std::ptrdiff_t>(rank), mag.end());
  return mag[rank];
}

}  // namespace csfa
