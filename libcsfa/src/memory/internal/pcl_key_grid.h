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
#include <optional>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace csfa::internal {

struct PclKey {
  std::uint32_t x = 0, y = 0, z = 0;
};

// Where a point falls: outside the workspace box, inside it but outside the tree's (float-compared) box,
// or inside both, with its key.
enum class Place { OutsideWorkspace, OutsideBox, Inside };
struct Located {
  Place place = Place::OutsideWorkspace;
  PclKey key;  // set when place == Inside
};

class PclKeyGrid {
 public:
  PclKeyGrid(double resolution, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi)
      : resolution_(resolution), inverse_(1.0 / resolution) {
    for (int a = 0; a < 3; ++a) {
      workspaceLo_[a] = lo[a];
      workspaceHi_[a] = hi[a];
      min_[a] = std::min(lo[a], hi[a]);
      max_[a] = std::max(lo[a], hi[a]);
    }
    keyBitSize(/*empty=*/true);
    setFastBox();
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

  // Where p falls, as within(p, workspace) then inBox(toFloat(p)) then key(toFloat(p)) answer it. The
  // fast way, with the axes side by side in SSE2 lanes (x, y in one register, z twice in another):
  // q = (p - min) * (1/w), and k = trunc(q + near) is the key when trunc(q - near) is the same integer
  // and under < k < over on every axis. That range keeps p inside the fast box (setFastBox), so
  // p is in the workspace and in the tree's box, and the float rounding of p moves PCL's quotient by at
  // most U / w; with < 1e-9 from either's arithmetic below 2^22, PCL's quotient is within near of q
  // and truncates to k too. In the range but near an integer, the key is PCL's division in the same
  // lanes. Anything else (near the boxes' faces, NaN: rare) takes those three tests themselves.
  Located locate(const Eigen::Vector3d& p) const {
    if (const std::optional<PclKey> k = fastKey(p)) return {Place::Inside, *k};
    return locateByTests(p);
  }
  // locate()'s fast way alone: the key, or nullopt where locate() takes the three tests.
  std::optional<PclKey> fastKey(const Eigen::Vector3d& p) const {
#if defined(__SSE2__)
    const __m128d inverse = _mm_load_pd(lanes_.inverse), near = _mm_load_pd(lanes_.near);
    const __m128d qxy = _mm_mul_pd(_mm_sub_pd(_mm_loadu_pd(p.data()), _mm_load_pd(lanes_.min)), inverse);
    const __m128d qzz = _mm_mul_pd(_mm_sub_pd(_mm_set1_pd(p.z()), _mm_load_pd(lanes_.min + 2)), inverse);
    // Lanes x, y, z, z of trunc(q - near) and trunc(q + near) (out of range or NaN: INT32_MIN).
    const __m128i below =
        _mm_unpacklo_epi64(_mm_cvttpd_epi32(_mm_sub_pd(qxy, near)), _mm_cvttpd_epi32(_mm_sub_pd(qzz, near)));
    const __m128i k =
        _mm_unpacklo_epi64(_mm_cvttpd_epi32(_mm_add_pd(qxy, near)), _mm_cvttpd_epi32(_mm_add_pd(qzz, near)));
    const __m128i inRange =
        _mm_and_si128(_mm_cmpgt_epi32(k, _mm_load_si128(reinterpret_cast<const __m128i*>(lanes_.under))),
                      _mm_cmpgt_epi32(_mm_load_si128(reinterpret_cast<const __m128i*>(lanes_.over)), k));
    if (_mm_movemask_epi8(_mm_and_si128(inRange, _mm_cmpeq_epi32(below, k))) == 0xFFFF) [[likely]]
      return lanes(k);
    if (_mm_movemask_epi8(inRange) != 0xFFFF) return std::nullopt;
    // In the fast box but a quotient near an integer (points on leaf planes): PCL's own division of the
    // float coordinates, in the same lanes.
    const __m128d resolution = _mm_load_pd(lanes_.resolution);
    const __m128d fxy = _mm_cvtps_pd(_mm_cvtpd_ps(_mm_loadu_pd(p.data())));
    const __m128d fzz = _mm_cvtps_pd(_mm_cvtpd_ps(_mm_set1_pd(p.z())));
    const __m128i divided = _mm_unpacklo_epi64(
        _mm_cvttpd_epi32(_mm_div_pd(_mm_sub_pd(fxy, _mm_load_pd(lanes_.min)), resolution)),
        _mm_cvttpd_epi32(_mm_div_pd(_mm_sub_pd(fzz, _mm_load_pd(lanes_.min + 2)), resolution)));
    return lanes(_mm_and_si128(divided, _mm_set1_epi32(static_cast<int>(mask_))));
#else
    return std::nullopt;
#endif
  }
#if defined(__SSE2__)
  static PclKey lanes(__m128i k) {  // lanes x, y, z of k
    return {static_cast<std::uint32_t>(_mm_cvtsi128_si32(k)),
            static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_shuffle_epi32(k, 1))),
            static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_shuffle_epi32(k, 2)))};
  }
#endif
  [[gnu::noinline]] Located locateByTests(const Eigen::Vector3d& p) const {
    if (!within(p, workspaceLo_, workspaceHi_)) return {Place::OutsideWorkspace, {}};
    const FloatPoint q = toFloat(p);
    if (!inBox(q)) return {Place::OutsideBox, {}};
    return {Place::Inside, key(q)};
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
      if (!violated) {
        setFastBox();
        return;
      }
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
  double minimum(int axis) const { return min_[axis]; }  // the tree box's minimum: leaf planes min + k w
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

  static constexpr double kNear = 1e-7;  // the arithmetic's share of locate()'s near

  // The fast box: the workspace cut to [F, G] on each axis, F the least float >= min, G the greatest
  // float < max. Rounding to float is monotone and keeps F and G, so a point in it is within the
  // workspace and its float is in [F, G], inside the tree's box. U bounds |float(p) - p| over it (half a
  // float ulp below 2^e, doubled); near = 1e-7 + U / w. q(p) is monotone in p, so keys in
  // [trunc(q(F)) + 2, trunc(q(G)) - 2] (and <= mask_) come from points in the fast box only. A near of
  // 1/4 or more leaves the range empty.
  void setFastBox() {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    double fastLo[3], fastHi[3], largest = 0.0;
    for (int a = 0; a < 3; ++a) {
      float f = static_cast<float>(min_[a]), g = static_cast<float>(max_[a]);
      if (static_cast<double>(f) < min_[a]) f = std::nextafter(f, kInf);
      if (static_cast<double>(g) >= max_[a]) g = std::nextafter(g, -kInf);
      fastLo[a] = std::max(workspaceLo_[a], static_cast<double>(f));
      fastHi[a] = std::min(workspaceHi_[a], static_cast<double>(g));
      largest = std::max({largest, std::abs(fastLo[a]), std::abs(fastHi[a])});
    }
    int exponent = 0;
    std::frexp(largest, &exponent);  // largest < 2^exponent
    const double near = kNear + std::ldexp(1.0, exponent - 24) * inverse_;
    const bool usable = near < 0.25 && std::isfinite(largest);
    for (int lane = 0; lane < 4; ++lane) {
      const int a = std::min(lane, 2);
      lanes_.min[lane] = min_[a];
      const double first = std::floor((fastLo[a] - min_[a]) * inverse_) + 2;
      const double last = std::min({std::floor((fastHi[a] - min_[a]) * inverse_) - 2, double(mask_), 0x1p22});
      lanes_.under[lane] = usable && first <= last ? static_cast<std::int32_t>(first) - 1
                                                   : std::numeric_limits<std::int32_t>::max();
      lanes_.over[lane] = usable && first <= last ? static_cast<std::int32_t>(last) + 1
                                                  : std::numeric_limits<std::int32_t>::min();
    }
    for (int lane = 0; lane < 2; ++lane) {
      lanes_.inverse[lane] = inverse_;
      lanes_.resolution[lane] = resolution_;
      lanes_.near[lane] = near;
    }
  }

  void setMask() { mask_ = depth_ >= 32 ? 0xFFFFFFFFu : ((1u << depth_) - 1u); }

  double resolution_, inverse_;
  double min_[3], max_[3];
  double workspaceLo_[3], workspaceHi_[3];  // the workspace box within() tests
  struct alignas(16) Lanes {  // locate()'s constants in its lanes (x, y, z, z; inverse and near twice)
    double min[4], inverse[2], near[2], resolution[2];
    std::int32_t under[4], over[4];  // the fast keys: under < k < over
  } lanes_;
  unsigned depth_ = 0;
  std::uint32_t mask_ = 0;  // the key bits the tree reads: 2^depth - 1
  bool defined_ = true;
};

}  // namespace csfa::internal
