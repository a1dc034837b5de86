// Fast backend: an open-addressing (linear probing) hash set of 64-bit packed leaf keys. The keys are
// PCL's own octree keys (internal/pcl_key_grid.h), so this backend answers every query exactly as the
// octree does; only the container differs. 8 bytes per slot, load kept in (0.5, 0.8]: 10-16 bytes per
// occupied leaf.
#include <cstdint>
#include <vector>

#include "csfa/error.h"
#include "internal/hash_memory.h"
#include "internal/pcl_key_grid.h"

namespace csfa::internal {

namespace {

constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // packed keys use 63 bits: never all ones
constexpr unsigned kBits = 21;                        // bits per axis; depth <= 21 is enforced
constexpr std::uint64_t kAxisMask = (std::uint64_t{1} << kBits) - 1;

std::uint64_t pack(const PclKey& k) {
  return (std::uint64_t{k.x} << (2 * kBits)) | (std::uint64_t{k.y} << kBits) | std::uint64_t{k.z};
}

// A 64-bit mixer (the murmur3 finaliser): neighbouring leaves land in unrelated slots.
inline std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return h;
}

class KeySet {
 public:
  KeySet() { rebuild(1024); }
  bool contains(std::uint64_t key) const {
    for (std::size_t i = slot(key);; i = next(i)) {
      const std::uint64_t s = slots_[i];
      if (s == key) return true;
      if (s == kEmpty) return false;
    }
  }
  // Returns true if `key` was not there.
  bool insert(std::uint64_t key) {
    std::size_t i = slot(key);
    for (;; i = next(i)) {
      const std::uint64_t s = slots_[i];
      if (s == key) return false;
      if (s == kEmpty) break;
    }
    slots_[i] = key;
    if (++size_ > limit_) rebuild(slots_.size() + slots_.size() / 2);
    return true;
  }
  std::size_t size() const { return size_; }
  std::size_t bytes() const { return slots_.capacity() * sizeof(std::uint64_t); }
  template <class F>
  void rewrite(F&& f) {
    std::vector<std::uint64_t> old;
    old.swap(slots_);
    slots_.assign(old.size(), kEmpty);
    size_ = 0;
    for (std::uint64_t k : old)
      if (k != kEmpty) insert(f(k));
  }

 private:
  // Multiply-shift range reduction: capacities need not be powers of two, so growth by 1.5x keeps the
  // table between 50% and 80% full.
  std::size_t slot(std::uint64_t key) const {
    return static_cast<std::size_t>((static_cast<unsigned __int128>(mix(key)) * slots_.size()) >> 64);
  }
  std::size_t next(std::size_t i) const { return i + 1 == slots_.size() ? 0 : i + 1; }
  void rebuild(std::size_t capacity) {
    std::vector<std::uint64_t> old;
    old.swap(slots_);
    slots_.assign(capacity, kEmpty);
    limit_ = capacity / 5 * 4;
    size_ = 0;
    for (std::uint64_t k : old)
      if (k != kEmpty) insert(k);
  }
  std::vector<std::uint64_t> slots_;
  std::size_t size_ = 0, limit_ = 0;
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
    return grid_.inBox(q) && set_.contains(pack(grid_.key(q)));
  }
  bool occupy(const Eigen::Vector3d& p) override {
    if (!inWorkspace(p)) return false;
    const auto q = PclKeyGrid::toFloat(p);
    if (grid_.inBox(q) && set_.contains(pack(grid_.key(q)))) return false;
    if (!grid_.inBox(q)) {
      // The octree grows a level; existing keys move up by the old side on the shifted axes.
      grid_.adopt(q, set_.size() == 0, [this](int axis, std::uint32_t cells) {
        const unsigned shift = axis == 0 ? 2 * kBits : axis == 1 ? kBits : 0;
        set_.rewrite([&](std::uint64_t k) { return k + (std::uint64_t{cells} << shift); });
      });
      checkDepth();
    }
    set_.insert(pack(grid_.key(q)));
    return true;
  }
  std::size_t occupiedLeaves() const override { return set_.size(); }
  std::size_t bytes() const override { return set_.bytes(); }

 private:
  void checkDepth() const {
    if (grid_.depth() > kBits)
      throw ParameterError("hash memory: more than 2^21 leaves per axis (use a wider --leaf)");
  }
  PclKeyGrid grid_;
  KeySet set_;
};

}  // namespace

std::unique_ptr<VisitedMemory> makeHashMemory(const MemoryOptions& options) {
  return std::make_unique<HashMemory>(options);
}

}  // namespace csfa::internal
