#pragma once
// PCL's octree key arithmetic, replicated exactly so that a backend keyed on these integers answers every
// query as OctreePointCloudOccupancy<PointXYZ> does (pcl/octree/impl/octree_pointcloud.hpp, PCL 1.13:
// defineBoundingBox -> getKeyBitSize, isPointWithinBoundingBox, genOctreeKeyforPoint,
// adoptBoundingBoxToPoint). The subtle parts, all reproduced:
//   * points are converted to float before anything else; the box and the leaf width stay double;
//   * the box is re-centred so that its side is 2^depth leaves (the grid is NOT aligned to the
//     workspace minimum);
//   * a key is (p - min) / w truncated to an unsigned int; the tree reads only its low `depth` bits;
//   * occupying a point outside the (float-compared) box grows the tree by one level and moves the
//     minimum down by the old side on every axis whose upper bound was not violated.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace csfa::internal {

struct PclKey {
  std::uint32_t x = 0, y = 0, z = 0;
};

class PclKeyGrid {
 public:
  PclKeyGrid(double resolution, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi)
      : resolution_(resolution), inverse_(1.0 / resolution) {
    for (int a = 0; a < 3; ++a) {
      min_[a] = std::min(lo[a], hi[a]);
      max_[a] = std::max(lo[a], hi[a]);
    }
    keyBitSize(/*empty=*/true);
  }

  // Float coordinates as PCL stores them.
  struct FloatPoint {
    float v[3];
  };
  static FloatPoint toFloat(const Eigen::Vector3d& p) {
    return {{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())}};
  }

  // The six comparisons combined without branches (they are all made; the answer is the same).
  bool inBox(const FloatPoint& p) const {
    return !((p.v[0] < min_[0]) | (p.v[1] < min_[1]) | (p.v[2] < min_[2]) | (p.v[0] >= max_[0]) |
             (p.v[1] >= max_[1]) | (p.v[2] >= max_[2]));
  }

  // genOctreeKeyforPoint, masked to the bits the tree walks (OctreeKey::getChildIdxWithDepthMask).
  // The quotient is formed by a multiplication with 1/w. It and PCL's correctly rounded division are
  // both within ~1e-9 of the exact quotient for keys < 2^21, so their integer parts agree unless the
  // quotient lies within 1e-7 of an integer; only then is the division itself done. The key is PCL's
  // bit for bit.
  // The three axes are computed side by side with one branch for the rare quotient near an integer.
  PclKey key(const FloatPoint& p) const {
    std::uint32_t whole[3];
    bool near = false;
    for (int a = 0; a < 3; ++a) {
      const double q = (static_cast<double>(p.v[a]) - min_[a]) * inverse_;
      whole[a] = static_cast<std::uint32_t>(q);
      const double f = q - static_cast<double>(whole[a]);
      near = near | !(f > 1e-7) | !(f < 1.0 - 1e-7);
    }
    if (near) [[unlikely]]
      for (int a = 0; a < 3; ++a) whole[a] = axisKey(p.v[a], a);
    return {whole[0] & mask_, whole[1] & mask_, whole[2] & mask_};
  }
  // Only for points inBox(): then d >= 0, so truncation is floor (and cheaper than std::floor).
  std::uint32_t axisKey(float v, int a) const {
    const double d = v - min_[a];
    const double q = d * inverse_;
    const auto whole = static_cast<std::uint32_t>(q);
    const double f = q - static_cast<double>(whole);
    if (f > 1e-7 && f < 1.0 - 1e-7) return whole;
    return static_cast<std::uint32_t>(d / resolution_);
  }

  // adoptBoundingBoxToPoint for a non-empty tree. Calls shift(axis, cells) for every level added on
  // every axis whose minimum moved down by `cells` leaves (existing keys grow by that much).
  template <class Shift>
  void adopt(const FloatPoint& p, bool empty, Shift&& shift) {
    constexpr float kMinValue = std::numeric_limits<float>::epsilon();
    while (true) {
      bool lower[3], upper[3];
      bool violated = !defined_;
      for (int a = 0; a < 3; ++a) {
        lower[a] = p.v[a] < min_[a];
        upper[a] = p.v[a] >= max_[a];
        violated = violated || lower[a] || upper[a];
      }
      if (!violated) return;
      if (defined_) {
        const double side = static_cast<double>(1u << depth_) * resolution_;
        const std::uint32_t cells = 1u << depth_;
        for (int a = 0; a < 3; ++a)
          if (!upper[a]) {
            min_[a] -= side;
            shift(a, cells);
          }
        ++depth_;
        setMask();
        const double grown = static_cast<double>(1u << depth_) * resolution_ - kMinValue;
        for (int a = 0; a < 3; ++a) max_[a] = min_[a] + grown;
      } else {
        for (int a = 0; a < 3; ++a) {
          min_[a] = p.v[a] - resolution_ / 2;
          max_[a] = p.v[a] + resolution_ / 2;
        }
        keyBitSize(empty);
        defined_ = true;
      }
    }
  }

  unsigned depth() const { return depth_; }
  // Whether the double point lies in [lo, hi] on every axis (Aabb::contains without branches).
  static bool within(const Eigen::Vector3d& p, const double (&lo)[3], const double (&hi)[3]) {
    return (p.x() >= lo[0]) & (p.y() >= lo[1]) & (p.z() >= lo[2]) & (p.x() <= hi[0]) & (p.y() <= hi[1]) &
           (p.z() <= hi[2]);
  }

 private:
  void keyBitSize(bool empty) {
    constexpr float kMinValue = std::numeric_limits<float>::epsilon();
    std::uint32_t maxKey[3];
    for (int a = 0; a < 3; ++a)
      maxKey[a] = static_cast<std::uint32_t>(std::ceil((max_[a] - min_[a] - kMinValue) / resolution_));
    const std::uint32_t maxVoxels =
        std::max<std::uint32_t>(std::max(std::max(maxKey[0], maxKey[1]), maxKey[2]), 2);
    depth_ = std::max<std::uint32_t>(
        std::min<std::uint32_t>(32, static_cast<std::uint32_t>(std::ceil(std::log2(maxVoxels) - kMinValue))),
        0);
    setMask();
    const double side = static_cast<double>(1u << depth_) * resolution_;
    if (empty) {
      for (int a = 0; a < 3; ++a) {
        const double over = (side - (max_[a] - min_[a])) / 2.0;
        if (over > kMinValue) {
          min_[a] -= over;
          max_[a] += over;
        }
      }
    } else {
      for (int a = 0; a < 3; ++a) max_[a] = min_[a] + side;
    }
  }

  void setMask() { mask_ = depth_ >= 32 ? 0xFFFFFFFFu : ((1u << depth_) - 1u); }

  double resolution_, inverse_;
  double min_[3], max_[3];
  unsigned depth_ = 0;
  std::uint32_t mask_ = 0;  // the key bits the tree reads: 2^depth - 1
  bool defined_ = true;
};

}  // namespace csfa::internal
