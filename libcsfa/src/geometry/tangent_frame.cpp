#include "csfa/geometry/tangent_frame.h"

#include <Eigen/Geometry>
#include <array>
#include <bit>
#include <cstdint>

#include "csfa/geometry/unit_vector.h"

namespace csfa {

namespace {

// x of the frame of unit n: Gram-Schmidt of the basis vector with the smallest |n_i| (first on ties).
Eigen::Vector3d frameX(const Eigen::Vector3d& n) {
  int i = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(n[k]) < std::abs(n[i])) i = k;
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(i);
  return (e - e.dot(n) * n).normalized();
}

// The recent normals' x, for n and -n alike. A scan asks for the frame of each reading's normal when it
// pushes its neighbours, and again for the sensor's axis at each of them (the same normal, negated), so
// a hit saves the square root and division of the Gram-Schmidt step. x is the same bits for n and -n:
// -n picks the same basis vector, and (-a)(-n) = a n exactly; y = n x x is always computed afresh. A
// key equal to n up to the signs of zeros holds the same x too (a zero component is the one picked, or
// gives +0 in x either way).
struct FrameMemo {
  static constexpr std::size_t kSlots = 64;
  struct Slot {
    Eigen::Vector3d n = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    Eigen::Vector3d x;
  };
  std::array<Slot, kSlots> slots;
  static std::size_t slotOf(const Eigen::Vector3d& n) {
    std::uint64_t h = 0;
    for (int k = 0; k < 3; ++k) h = (h ^ (std::bit_cast<std::uint64_t>(n[k]) << 1)) * 0x9E3779B97F4A7C15ull;
    return static_cast<std::size_t>(h >> 58);  // the top 6 bits; the sign bits were shifted out
  }
};

}  // namespace

TangentFrame tangentFrame(const Eigen::Vector3d& normal) {
  const Eigen::Vector3d n = unitVector(normal);
  thread_local FrameMemo memo;
  FrameMemo::Slot& slot = memo.slots[FrameMemo::slotOf(n)];
  if (!(slot.n == n || slot.n == -n)) slot = {n, frameX(n)};
  return {slot.x, n.cross(slot.x)};
}

}  // namespace csfa
