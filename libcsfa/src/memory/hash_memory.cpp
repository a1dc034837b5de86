// Fast backend: an open-addressing (linear probing) hash of 4x4x4 bricks of leaves, each slot a brick key
// and a 64-bit occupancy mask. The leaf keys are PCL's own octree keys (internal/pcl_key_grid.h), so this
// backend answers every query exactly as the octree does; only the container differs. 16 bytes per
// slot, load kept in (0.5, 0.8]: 20-32 bytes per brick, i.e. 2-3 bytes per leaf on a scanned surface
// (a brick cut by a surface holds ~8-16 visited leaves) and at most 32 for isolated leaves.
#include "memory/internal/hash_memory.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "csfa/error.h"
#include "memory/internal/pcl_key_grid.h"

namespace csfa::internal {

__extension__ typedef unsigned __int128 Wide;  // the 128-bit product of the range reduction

namespace {

// Leaves are grouped in bricks of 4 x 4 x 4; a slot holds a brick's key and a 64-bit occupancy mask.
// A scan visits leaves along a surface, so consecutive calls mostly hit the brick of the previous call
// (one cache line holds four slots) instead of a random slot per leaf.
constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // brick keys use 57 bits: never all ones
constexpr unsigned kBits = 21;                       // bits per axis of a leaf key; depth <= 21 enforced
constexpr unsigned kBrickBits = kBits - 2;

std::uint64_t brickOf(const PclKey& k) {
  return (std::uint64_t{k.x >> 2} << (2 * kBrickBits)) | (std::uint64_t{k.y >> 2} << kBrickBits) |
         std::uint64_t{k.z >> 2};
}
std::uint64_t bitOf(const PclKey& k) {
  return std::uint64_t{1} << ((k.x & 3u) << 4 | (k.y & 3u) << 2 | (k.z & 3u));
}

// A 64-bit mixer (the murmur3 finaliser): neighbouring bricks land in unrelated slots.
inline std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return h;
}

class BrickSet {
 public:
  BrickSet() { rebuild(256); }
  bool contains(const PclKey& k) const {
    const std::uint64_t brick = brickOf(k);
    std::uint32_t& hint = hints_[hintOf(k)];
    if (slots_[hint].brick == brick) return (slots_[hint].bits & bitOf(k)) != 0;
    for (std::size_t i = slot(brick);; i = next(i)) {
      const Slot& s = slots_[i];
      if (s.brick == brick) {
        hint = static_cast<std::uint32_t>(i);
        return (s.bits & bitOf(k)) != 0;
      }
      if (s.brick == kEmpty) return false;
    }
  }
  // Starts loading the slot contains(k) will read first, unless the hint already names it.
  void prefetch(const PclKey& k) const {
    const std::uint64_t brick = brickOf(k);
    if (slots_[hints_[hintOf(k)]].brick != brick) __builtin_prefetch(&slots_[slot(brick)]);
  }
  // Returns true if `k` was not there.
  bool insert(const PclKey& k) {
    const std::uint64_t brick = brickOf(k), bit = bitOf(k);
    std::uint32_t& hint = hints_[hintOf(k)];
    std::size_t i = slots_[hint].brick == brick ? hint : slot(brick);
    for (;; i = next(i)) {
      Slot& s = slots_[i];
      if (s.brick == brick) {
        if (s.bits & bit) return false;
        s.bits |= bit;
        ++leaves_;
        hint = static_cast<std::uint32_t>(i);
        return true;
      }
      if (s.brick == kEmpty) break;
    }
    slots_[i] = {brick, bit};
    hint = static_cast<std::uint32_t>(i);
    ++leaves_;
    if (++bricks_ > limit_) rebuild(slots_.size() + slots_.size() / 2);
    return true;
  }
  std::size_t size() const { return leaves_; }
  std::size_t bytes() const { return slots_.capacity() * sizeof(Slot); }
  // Every stored leaf key, then the set emptied (used when the octree grows and keys move).
  std::vector<PclKey> drain() {
    std::vector<PclKey> keys;
    keys.reserve(leaves_);
    for (const Slot& s : slots_) {
      if (s.brick == kEmpty) continue;
      const auto bx = static_cast<std::uint32_t>(s.brick >> (2 * kBrickBits)) << 2;
      const auto by = static_cast<std::uint32_t>((s.brick >> kBrickBits) & ((1u << kBrickBits) - 1)) << 2;
      const auto bz = static_cast<std::uint32_t>(s.brick & ((1u << kBrickBits) - 1)) << 2;
      for (unsigned b = 0; b < 64; ++b)
        if (s.bits >> b & 1u) keys.push_back({bx | (b >> 4), by | ((b >> 2) & 3u), bz | (b & 3u)});
    }
    slots_.clear();
    leaves_ = bricks_ = 0;
    rebuild(256);
    return keys;
  }

 private:
  struct Slot {
    std::uint64_t brick;
    std::uint64_t bits;
  };
  // Multiply-shift range reduction: capacities need not be powers of two, so growth by 1.5x keeps the
  // table between 50% and 80% full.
  std::size_t slot(std::uint64_t brick) const {
    return static_cast<std::size_t>((static_cast<Wide>(mix(brick)) * slots_.size()) >> 64);
  }
  std::size_t next(std::size_t i) const { return i + 1 == slots_.size() ? 0 : i + 1; }
  void rebuild(std::size_t capacity) {
    std::vector<Slot> old;
    old.swap(slots_);
    slots_.assign(capacity, Slot{kEmpty, 0});
    hints_.fill(0);
    limit_ = capacity / 5 * 4;
    for (const Slot& s : old) {
      if (s.brick == kEmpty) continue;
      std::size_t i = slot(s.brick);
      while (slots_[i].brick != kEmpty) i = next(i);
      slots_[i] = s;
    }
  }
  std::vector<Slot> slots_;
  std::size_t leaves_ = 0, bricks_ = 0, limit_ = 0;
  // Slots of recently touched bricks, direct-mapped on the brick's low coordinate bits: a scan's
  // consecutive calls stay among a few neighbouring bricks. Only hints, checked against the key.
  static std::size_t hintOf(const PclKey& k) {
    return ((k.x >> 2) & 3u) << 4 | ((k.y >> 2) & 3u) << 2 | ((k.z >> 2) & 3u);
  }
  mutable std::array<std::uint32_t, 64> hints_{};
};

class HashMemory final : public VisitedMemory {
 public:
  explicit HashMemory(const MemoryOptions& options)
      : VisitedMemory(options), grid_(options.leafWidth, options.workspace.min, options.workspace.max) {
    checkDepth();
  }
  bool occupied(const Eigen::Vector3d& p) const override {
    if (!inWorkspace(p)) return true;
    const auto q = PclKeyGrid::toFloat(p);
    return grid_.inBox(q) && set_.contains(grid_.key(q));
  }
  // Keys first, with a prefetch of each slot, then the look-ups: the misses overlap.
  void occupiedMany(std::span<const Eigen::Vector3d> points, std::span<bool> answers) const override {
    constexpr std::size_t kChunk = 8;
    for (std::size_t first = 0; first < points.size(); first += kChunk) {
      const std::size_t n = std::min(kChunk, points.size() - first);
      PclKey keys[kChunk];
      bool look[kChunk];
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d& p = points[first + i];
        look[i] = false;
        if (!inWorkspace(p)) {
          answers[first + i] = true;
          continue;
        }
        const auto q = PclKeyGrid::toFloat(p);
        if (!grid_.inBox(q)) {
          answers[first + i] = false;
          continue;
        }
        keys[i] = grid_.key(q);
        look[i] = true;
        set_.prefetch(keys[i]);
      }
      for (std::size_t i = 0; i < n; ++i)
        if (look[i]) answers[first + i] = set_.contains(keys[i]);
    }
  }
  bool occupy(const Eigen::Vector3d& p) override {
    if (!inWorkspace(p)) return false;
    const auto q = PclKeyGrid::toFloat(p);
    if (!grid_.inBox(q)) {
      // The octree grows a level; existing keys move up by the old side on the shifted axes.
      std::vector<PclKey> keys = set_.drain();
      grid_.adopt(q, keys.empty(), [&](int axis, std::uint32_t cells) {
        for (PclKey& k : keys) (axis == 0 ? k.x : axis == 1 ? k.y : k.z) += cells;
      });
      checkDepth();
      for (const PclKey& k : keys) set_.insert(k);
    }
    return set_.insert(grid_.key(q));
  }
  std::size_t occupiedLeaves() const override { return set_.size(); }
  std::size_t bytes() const override { return set_.bytes(); }

 private:
  void checkDepth() const {
    if (grid_.depth() > kBits)
      throw ParameterError("hash memory: more than 2^21 leaves per axis (use a wider --leaf)");
  }
  PclKeyGrid grid_;
  BrickSet set_;
};

}  // namespace

std::unique_ptr<VisitedMemory> makeHashMemory(const MemoryOptions& options) {
  return std::make_unique<HashMemory>(options);
}

}  // namespace csfa::internal
