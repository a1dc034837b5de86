// Proximity backend: "visited" means "within the exclusion radius r of a point already taken". Unlike
// leaves of a grid, a ball does not depend on how the surface is oriented against the world axes; why a
// step never lands in the ball of its start is in scan/simulated_scan.h (the online mode).
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "internal/proximity_memory.h"

namespace csfa::internal {

namespace {

class ProximityMemory final : public VisitedMemory {
 public:
  explicit ProximityMemory(const MemoryOptions& options)
      : VisitedMemory(options), radius_(options.leafWidth), inv_(1.0 / options.leafWidth) {}

  bool occupied(const Eigen::Vector3d& p) const override {
    if (!inWorkspace(p)) return true;
    return nearAny(p);
  }
  bool occupy(const Eigen::Vector3d& p) override {
    if (!inWorkspace(p) || nearAny(p)) return false;
    cells_[key(cell(p))].push_back(p);
    ++count_;
    return true;
  }
  std::size_t occupiedLeaves() const override { return count_; }
  std::size_t bytes() const override {
    return count_ * sizeof(Eigen::Vector3d) + cells_.size() * (sizeof(std::uint64_t) + sizeof(std::vector<Eigen::Vector3d>) + 16);
  }

 private:
  Eigen::Array3i cell(const Eigen::Vector3d& p) const {
    return ((p - options_.workspace.min) * inv_).array().floor().cast<int>();
  }
  static std::uint64_t key(const Eigen::Array3i& c) {
    return (std::uint64_t(std::uint32_t(c.x()) & 0x1FFFFF) << 42) | (std::uint64_t(std::uint32_t(c.y()) & 0x1FFFFF) << 21) |
           std::uint64_t(std::uint32_t(c.z()) & 0x1FFFFF);
  }
  // Any stored point within r of p (cells are r wide, so the 27 around p's cell hold every candidate).
  bool nearAny(const Eigen::Vector3d& p) const {
    const Eigen::Array3i c = cell(p);
    const double r2 = radius_ * radius_;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(c + Eigen::Array3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const auto& q : it->second)
            if ((q - p).squaredNorm() < r2) return true;
        }
    return false;
  }

  double radius_, inv_;
  std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3d>> cells_;
  std::size_t count_ = 0;
};

}  // namespace

std::unique_ptr<VisitedMemory> makeProximityMemory(const MemoryOptions& options) {
  return std::make_unique<ProximityMemory>(options);
}

}  // namespace csfa::internal
