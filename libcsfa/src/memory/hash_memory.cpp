// Fast backend: an open-addressing (linear probing) hash of 8x8x8 bricks of leaves. A slot is a brick key
// (8 bytes, in one array) and the brick's 512-bit occupancy mask (one 64-byte cache line, in a second
// array at the same index). The leaf keys are PCL's own octree keys (internal/pcl_key_grid.h), so this
// backend answers every query exactly as the octree does; only the container differs. 72 bytes per
// slot, load kept in (0.5, 0.8]: 90-144 bytes per brick, i.e. about 1-2 bytes per leaf on a scanned
// surface (a brick cut by a surface holds ~64-128 visited leaves) and at most 144 for isolated leaves;
// plus 8 KB of brick hints in the object itself (not in bytes()).
#include "memory/internal/hash_memory.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "csfa/error.h"
#include "memory/internal/pcl_key_grid.h"

namespace csfa::internal {

__extension__ typedef unsigned __int128 Wide;  // the 128-bit product of the range reduction

namespace {

// Leaves are grouped in bricks of 8 x 8 x 8. A scan visits leaves along a surface, so consecutive calls
// mostly read the brick of the previous call: a neighbour one step (about two leaves) away lies in the
// same brick about three times in four, and then costs no look-up in the table at all (the hints below).
constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // brick keys use 54 bits: never all ones
constexpr unsigned kBits = 21;                       // bits per axis of a leaf key; depth <= 21 enforced
constexpr unsigned kBrickBits = kBits - 3;

std::uint64_t brickOf(const PclKey& k) {
  return (std::uint64_t{k.x >> 3} << (2 * kBrickBits)) | (std::uint64_t{k.y >> 3} << kBrickBits) |
         std::uint64_t{k.z >> 3};
}
// The leaf's word of the mask (its x in the brick) and its bit in that word (y, z).
unsigned wordOf(const PclKey& k) { return k.x & 7u; }
std::uint64_t bitOf(const PclKey& k) { return std::uint64_t{1} << ((k.y & 7u) << 3 | (k.z & 7u)); }

// A 64-bit mixer (the murmur3 finaliser): neighbouring bricks land in unrelated slots.
inline std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return h;
}

// A brick's leaves: one cache line.
struct alignas(64) Mask {
  std::uint64_t w[8] = {};  // w[x] bit (y * 8 + z): leaf (x, y, z) of the brick
};
// The leaves of every brick the table does not hold: none. Read through hints, never written.
Mask noLeaves;

class BrickSet {
 public:
  BrickSet() { rebuild(64); }
  // The brick's hint first; the table (then the hint is rewritten) only when it names another brick.
  // The rare paths are calls of their own, so the common one saves no registers.
  bool contains(const PclKey& k) const {
    const Hint& hint = hints_[hintOf(k)];
    if (hint.brick == brickOf(k)) [[likely]]
      return (hint.mask->w[wordOf(k)] & bitOf(k)) != 0;
    return containsMissed(k);
  }
  // Returns true if `k` was not there.
  bool insert(const PclKey& k) {
    const Hint& hint = hints_[hintOf(k)];
    if (hint.brick == brickOf(k) && hint.mask != &noLeaves) [[likely]]
      return setBit(*hint.mask, k);
    return insertMissed(k);
  }
  std::size_t size() const { return leaves_; }
  std::size_t bytes() const {
    return keys_.capacity() * sizeof(std::uint64_t) + masks_.capacity() * sizeof(Mask);
  }
  // Every stored leaf key, then the set emptied (used when the octree grows and keys move).
  std::vector<PclKey> drain() {
    std::vector<PclKey> keys;
    keys.reserve(leaves_);
    for (std::size_t i = 0; i < keys_.size(); ++i) {
      const std::uint64_t b = keys_[i];
      if (b == kEmpty) continue;
      const auto bx = static_cast<std::uint32_t>(b >> (2 * kBrickBits)) << 3;
      const auto by = static_cast<std::uint32_t>((b >> kBrickBits) & ((1u << kBrickBits) - 1)) << 3;
      const auto bz = static_cast<std::uint32_t>(b & ((1u << kBrickBits) - 1)) << 3;
      for (unsigned x = 0; x < 8; ++x)
        for (unsigned bit = 0; bit < 64; ++bit)
          if (masks_[i].w[x] >> bit & 1u) keys.push_back({bx | x, by | (bit >> 3), bz | (bit & 7u)});
    }
    keys_.clear();
    masks_.clear();
    leaves_ = bricks_ = 0;
    rebuild(64);
    return keys;
  }

 private:
  // A recently touched brick: its key and its mask in masks_, or noLeaves for a brick the table does
  // not hold. The hint of brick b lives at hints_[hintOf(b)] and nowhere else, so adding b (which
  // rewrites that hint) is all it takes to keep "absent" true.
  struct Hint {
    std::uint64_t brick = kEmpty;  // never a brick key
    Mask* mask = &noLeaves;
  };

  // The table's answer for `brick`, remembered as its hint.
  const Hint& find(std::uint64_t brick) const {
    Hint& hint = hints_[hintOf(brick)];
    for (std::size_t i = slot(brick);; i = next(i)) {
      if (keys_[i] == brick) {
        hint = {brick, &masks_[i]};
        return hint;
      }
      if (keys_[i] == kEmpty) {
        hint = {brick, &noLeaves};
        return hint;
      }
    }
  }
  [[gnu::noinline]] bool containsMissed(const PclKey& k) const {
    return (find(brickOf(k)).mask->w[wordOf(k)] & bitOf(k)) != 0;
  }
  [[gnu::noinline]] bool insertMissed(const PclKey& k) {
    Mask* mask = find(brickOf(k)).mask;
    return mask == &noLeaves ? insertBrick(k) : setBit(*mask, k);
  }
  bool setBit(Mask& mask, const PclKey& k) {
    std::uint64_t& w = mask.w[wordOf(k)];
    const bool fresh = (w & bitOf(k)) == 0;
    w |= bitOf(k);
    leaves_ += fresh;
    return fresh;
  }
  // Adds the brick of `k` (absent) holding only `k`.
  bool insertBrick(const PclKey& k) {
    const std::uint64_t brick = brickOf(k);
    std::size_t i = slot(brick);
    while (keys_[i] != kEmpty) i = next(i);
    keys_[i] = brick;
    masks_[i].w[wordOf(k)] = bitOf(k);
    hints_[hintOf(brick)] = {brick, &masks_[i]};
    ++leaves_;
    if (++bricks_ > limit_) rebuild(keys_.size() + keys_.size() / 2);
    return true;
  }
  // Multiply-shift range reduction: capacities need not be powers of two, so growth by 1.5x keeps the
  // table between 50% and 80% full.
  std::size_t slot(std::uint64_t brick) const {
    return static_cast<std::size_t>((static_cast<Wide>(mix(brick)) * keys_.size()) >> 64);
  }
  std::size_t next(std::size_t i) const { return i + 1 == keys_.size() ? 0 : i + 1; }
  void rebuild(std::size_t capacity) {
    std::vector<std::uint64_t> oldKeys;
    std::vector<Mask> oldMasks;
    oldKeys.swap(keys_);
    oldMasks.swap(masks_);
    keys_.assign(capacity, kEmpty);
    masks_.assign(capacity, Mask{});
    hints_.fill(Hint{});
    limit_ = capacity / 5 * 4;
    for (std::size_t j = 0; j < oldKeys.size(); ++j) {
      if (oldKeys[j] == kEmpty) continue;
      std::size_t i = slot(oldKeys[j]);
      while (keys_[i] != kEmpty) i = next(i);
      keys_[i] = oldKeys[j];
      masks_[i] = oldMasks[j];
    }
  }
  std::vector<std::uint64_t> keys_;  // brick key or kEmpty, by slot
  mutable std::vector<Mask> masks_;  // the brick's leaves, by slot (hints hand out writable pointers)
  std::size_t leaves_ = 0, bricks_ = 0, limit_ = 0;
  // Hints of recently touched bricks, direct-mapped on the brick's low coordinate bits: a scan's
  // consecutive calls stay among a few neighbouring bricks. Checked against the key before use.
  static constexpr unsigned kHintBits = 3;
  static constexpr std::uint32_t kHintMask = (1u << kHintBits) - 1;
  static std::size_t hintOf(const PclKey& k) {
    return ((k.x >> 3) & kHintMask) << (2 * kHintBits) | ((k.y >> 3) & kHintMask) << kHintBits |
           ((k.z >> 3) & kHintMask);
  }
  static std::size_t hintOf(std::uint64_t brick) {
    return ((brick >> (2 * kBrickBits)) & kHintMask) << (2 * kHintBits) |
           ((brick >> kBrickBits) & kHintMask) << kHintBits | (brick & kHintMask);
  }
  mutable std::array<Hint, std::size_t{1} << (3 * kHintBits)> hints_{};
};

class HashMemory final : public VisitedMemory {
 public:
  explicit HashMemory(const MemoryOptions& options)
      : VisitedMemory(options), grid_(options.leafWidth, options.workspace.min, options.workspace.max) {
    checkDepth();
  }
  bool occupied(const Eigen::Vector3d& p) const override { return lookUp(p); }
  // One look-up after another: no branch depends on an answer, so their loads overlap.
  void occupiedMany(std::span<const Eigen::Vector3d> points, std::span<bool> answers) const override {
    for (std::size_t i = 0; i < points.size(); ++i) answers[i] = lookUp(points[i]);
  }
  bool occupy(const Eigen::Vector3d& p) override {
    if (const std::optional<PclKey> k = grid_.fastKey(p)) [[likely]]
      return set_.insert(*k);
    return occupyByTests(p);
  }
  std::size_t occupiedLeaves() const override { return set_.size(); }
  std::size_t bytes() const override { return set_.bytes(); }

 private:
  bool lookUp(const Eigen::Vector3d& p) const {
    if (const std::optional<PclKey> k = grid_.fastKey(p)) [[likely]]
      return set_.contains(*k);
    return occupiedByTests(p);
  }
  // The rare points (near the faces of the boxes, a quotient near an integer), by locate().
  [[gnu::noinline]] bool occupiedByTests(const Eigen::Vector3d& p) const {
    const Located at = grid_.locate(p);
    return at.place == Place::Inside ? set_.contains(at.key) : at.place == Place::OutsideWorkspace;
  }
  [[gnu::noinline]] bool occupyByTests(const Eigen::Vector3d& p) {
    const Located at = grid_.locate(p);
    if (at.place == Place::Inside) return set_.insert(at.key);
    if (at.place == Place::OutsideWorkspace) return false;
    // Outside the tree's box: the octree grows a level; existing keys move up by the old side on the
    // shifted axes.
    const auto q = PclKeyGrid::toFloat(p);
    std::vector<PclKey> keys = set_.drain();
    grid_.adopt(q, keys.empty(), [&](int axis, std::uint32_t cells) {
      for (PclKey& k : keys) (axis == 0 ? k.x : axis == 1 ? k.y : k.z) += cells;
    });
    checkDepth();
    for (const PclKey& k : keys) set_.insert(k);
    return set_.insert(grid_.key(q));
  }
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
