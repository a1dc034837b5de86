// Proximity backend: "visited" means "within the exclusion radius r of a point already taken". Unlike
// leaves of a grid, a ball does not depend on how the surface is oriented against the world axes; why a
// step never lands in the ball of its start is in scan/simulated_scan.h (the online mode).
//
// Storage: cells of width 2r, so a ball of radius r around p reaches exactly two cells per axis (the
// one holding p and the neighbour on the side of p's nearer cell face): 8 cells per query. Cells live in
// an open-addressing table (linear probing, load <= 1/2) whose slots head singly linked lists of
// points stored in one array: about 40 bytes per point, no allocation per cell.
#include "memory/internal/proximity_memory.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace csfa::internal {

namespace {

class ProximityMemory final : public VisitedMemory {
 public:
  explicit ProximityMemory(const MemoryOptions& options)
      : VisitedMemory(options), radius2_(options.radius * options.radius), inv_(0.5 / options.radius) {
    table_.assign(1 << 12, Slot{});
    mask_ = table_.size() - 1;
  }

  bool occupied(const Eigen::Vector3d& p) const override {
    if (!inWorkspace(p)) return true;
    return nearAny(p);
  }
  bool occupy(const Eigen::Vector3d& p) override {
    if (!inWorkspace(p) || nearAny(p)) return false;
    if (2 * (cells_ + 1) > table_.size()) grow();
    const std::uint64_t key = cellKey(cellOfPoint(p));
    Slot& slot = find(key);
    if (slot.key == 0) {
      slot.key = key;
      slot.head = -1;
      ++cells_;
    }
    points_.push_back(p);
    next_.push_back(slot.head);
    slot.head = static_cast<std::int32_t>(points_.size() - 1);
    return true;
  }
  std::size_t occupiedLeaves() const override { return points_.size(); }
  std::size_t bytes() const override {
    return points_.capacity() * sizeof(Eigen::Vector3d) + next_.capacity() * sizeof(std::int32_t) +
           table_.capacity() * sizeof(Slot);
  }

 private:
  struct Slot {
    std::uint64_t key = 0;  // packed cell + 1; 0 = empty
    std::int32_t head = -1;
  };

  Eigen::Vector3d scaled(const Eigen::Vector3d& p) const { return (p - options_.workspace.min) * inv_; }
  static Eigen::Array3i cellOf(const Eigen::Vector3d& s) { return s.array().floor().cast<int>(); }
  Eigen::Array3i cellOfPoint(const Eigen::Vector3d& p) const { return cellOf(scaled(p)); }
  static std::uint64_t cellKey(const Eigen::Array3i& c) {
    return ((std::uint64_t(std::uint32_t(c.x()) & 0x1FFFFF) << 42) |
            (std::uint64_t(std::uint32_t(c.y()) & 0x1FFFFF) << 21) |
            std::uint64_t(std::uint32_t(c.z()) & 0x1FFFFF)) +
           1;
  }
  // splitmix64's finaliser: every key bit reaches the low bits the mask keeps (a bare multiply would
  // leave the x field, packed into the top bits, out of the index).
  std::size_t slotIndex(std::uint64_t key) const {
    key ^= key >> 30;
    key *= 0xBF58476D1CE4E5B9ull;
    key ^= key >> 27;
    key *= 0x94D049BB133111EBull;
    key ^= key >> 31;
    return static_cast<std::size_t>(key) & mask_;
  }
  Slot& find(std::uint64_t key) {
    std::size_t i = slotIndex(key);
    while (table_[i].key != 0 && table_[i].key != key) i = (i + 1) & mask_;
    return table_[i];
  }
  std::int32_t headOf(std::uint64_t key) const {
    std::size_t i = slotIndex(key);
    while (table_[i].key != 0) {
      if (table_[i].key == key) return table_[i].head;
      i = (i + 1) & mask_;
    }
    return -1;
  }
  void grow() {
    std::vector<Slot> old;
    old.swap(table_);
    table_.assign(old.size() * 2, Slot{});
    mask_ = table_.size() - 1;
    for (const Slot& s : old)
      if (s.key != 0) find(s.key) = s;
  }
  // Any stored point within r of p. p's cell and, per axis, the neighbour across p's nearer face.
  bool nearAny(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d s = scaled(p);
    const Eigen::Array3i c = cellOf(s);
    Eigen::Array3i side;
    for (int k = 0; k < 3; ++k) side[k] = (s[k] - c[k]) < 0.5 ? -1 : 1;
    for (int m = 0; m < 8; ++m) {
      const Eigen::Array3i q(c.x() + ((m & 1) ? side.x() : 0), c.y() + ((m & 2) ? side.y() : 0),
                             c.z() + ((m & 4) ? side.z() : 0));
      for (std::int32_t i = headOf(cellKey(q)); i >= 0; i = next_[i])
        if ((points_[i] - p).squaredNorm() < radius2_) return true;
    }
    return false;
  }

  double radius2_, inv_;
  std::vector<Slot> table_;
  std::size_t mask_ = 0, cells_ = 0;
  std::vector<Eigen::Vector3d> points_;
  std::vector<std::int32_t> next_;
};

}  // namespace

std::unique_ptr<VisitedMemory> makeProximityMemory(const MemoryOptions& options) {
  return std::make_unique<ProximityMemory>(options);
}

}  // namespace csfa::internal
