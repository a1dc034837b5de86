// Proximity backend: "visited" means "within the exclusion radius r of a point already taken". Unlike
// leaves of a grid, a ball does not depend on how the surface is oriented against the world axes; why a
// step never lands in the ball of its start is in scan/simulated_scan.h (the online mode).
//
// Which points are compared: cells of width 2r, so a ball of radius r around p reaches exactly two cells
// per axis (the one holding p and the neighbour on the side of p's nearer cell face): the 8 cells of a
// query. A point's cell is floor((x - box.min) / 2r) as computed below; the answer is "some stored point
// of those 8 cells has |x - p|^2 < r^2", in double, for the exact stored x.
//
// How they are stored (about 14 bytes per point instead of the 24 of a double point plus list links
// and a cell table): cells are grouped in bricks of 4 x 4 x 4, found through an open-addressing table
// (brick key, 64-bit mask of the cells that hold points, newest block). A brick's points live in a
// chain of 64-byte blocks of five 12-byte records: the point's cell in the brick, its position in that
// cell rounded to 16 bits per axis, and its insertion number. The rounded position decides almost every
// comparison: it is within one rounding step E (2r / 65536, checked when the point is stored) of the
// exact one, so a rounded distance below r - delta or above r + delta (delta = sqrt(3) E plus rounding
// slack) gives the exact answer. Only a distance within delta of r (a few in 10^4 comparisons on a
// noisy scan) reads the exact point back: the first `exactInMemory` exact points stay in memory, later
// ones are appended to an unnamed file in blocks and read back with one pread each. Answers are thus
// those of a plain list of double points, bit for bit.
#include "memory/internal/proximity_memory.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "csfa/error.h"
#include "io/internal/positioned_io.h"

namespace csfa::internal {

namespace {

constexpr std::uint32_t kNone = ~std::uint32_t{0};
constexpr double kSteps = 65536.0;  // rounding steps per cell and axis

// Exact points by insertion number: chunks of kChunk points, the first `inMemory` chunks' worth in
// memory, the others in an unnamed file (created in `folder` and unlinked at once). The chunk being
// filled is always in memory. When the file cannot be created every chunk stays in memory.
class ExactPoints {
 public:
  static constexpr std::size_t kChunk = std::size_t{1} << 16;

  ExactPoints(std::size_t inMemory, std::string folder)
      : memoryChunks_((inMemory + kChunk - 1) / kChunk), folder_(std::move(folder)) {
    filling_.reserve(kChunk);
  }
  ~ExactPoints() {
    if (fd_ >= 0) ::close(fd_);
  }
  ExactPoints(const ExactPoints&) = delete;
  ExactPoints& operator=(const ExactPoints&) = delete;

  void push(const Eigen::Vector3d& p) {
    filling_.push_back(p);
    if (filling_.size() == kChunk) retire();
  }
  Eigen::Vector3d at(std::uint32_t id) const {
    const std::size_t chunk = id / kChunk, offset = id % kChunk;
    if (chunk < kept_.size()) return kept_[chunk][offset];
    if (chunk == kept_.size() + spilled_) return filling_[offset];
    Eigen::Vector3d p;
    readAllAt(fd_, p.data(), sizeof(double) * 3,
              static_cast<off_t>(((chunk - kept_.size()) * kChunk + offset) * sizeof(double) * 3),
              folder_ + ": reading the visited points back");
    return p;
  }
  std::size_t bytes() const {
    return (kept_.size() * kChunk + filling_.capacity()) * sizeof(Eigen::Vector3d) +
           kept_.capacity() * sizeof(kept_[0]);
  }
  std::size_t spilledPoints() const { return spilled_ * kChunk; }

 private:
  void retire() {
    if (kept_.size() < memoryChunks_ || (spilled_ == 0 && !open())) {
      kept_.push_back(std::move(filling_));
      filling_ = {};
      filling_.reserve(kChunk);
      return;
    }
    writeAllAt(fd_, filling_.data(), kChunk * sizeof(Eigen::Vector3d),
               static_cast<off_t>(spilled_ * kChunk * sizeof(Eigen::Vector3d)),
               folder_ + ": writing the visited points");
    ++spilled_;
    filling_.clear();
  }
  // The file, once; false (and every chunk kept in memory from then on) when it cannot be created.
  bool open() {
    if (tried_) return fd_ >= 0;
    tried_ = true;
    static std::atomic<std::uint64_t> counter{0};
    std::error_code ec;
    const std::filesystem::path dir =
        folder_.empty() ? std::filesystem::temp_directory_path(ec) : std::filesystem::path(folder_);
    if (ec) return false;
    folder_ = dir.string();
    const std::filesystem::path file =
        dir / (".csfa-visited." + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".tmp");
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd_ >= 0) ::unlink(file.c_str());
    return fd_ >= 0;
  }

  std::size_t memoryChunks_;
  std::string folder_;
  std::vector<std::vector<Eigen::Vector3d>> kept_;  // chunks [0, kept_.size()) in memory
  std::size_t spilled_ = 0;                         // chunks in the file, after the kept ones
  std::vector<Eigen::Vector3d> filling_;            // the chunk being filled
  int fd_ = -1;
  bool tried_ = false;
};

class ProximityMemory final : public VisitedMemory {
 public:
  explicit ProximityMemory(const MemoryOptions& options)
      : VisitedMemory(options),
        radius2_(options.radius * options.radius),
        inv_(0.5 / options.radius),
        width_(2.0 * options.radius),
        exact_(options.exactInMemory, options.spillFolder) {
    const Eigen::Vector3d& lo = options.workspace.min;
    const Eigen::Vector3d& hi = options.workspace.max;
    const double magnitude = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()) + width_;
    tolerance_ = width_ / kSteps;
    // |rounded distance - exact distance| <= sqrt(3) E; the rest covers the rounding of the distances
    // themselves (relative 1e-15, absolute 1e-13 of the coordinates' magnitude).
    const double delta =
        1.7320508075688773 * tolerance_ * (1.0 + 1e-9) + 1e-12 * options.radius + std::ldexp(magnitude, -44);
    const double inner = std::max(0.0, options.radius - delta);
    inside2_ = inner * inner;
    outside2_ = (options.radius + delta) * (options.radius + delta);
    table_.assign(1 << 10, Brick{});
    mask_ = table_.size() - 1;
  }

  bool occupied(const Eigen::Vector3d& p) const override {
    if (!inWorkspace(p)) return true;
    return remembered(p);
  }
  bool occupy(const Eigen::Vector3d& p) override {
    if (!inWorkspace(p) || remembered(p)) return false;
    insert(p);
    return true;
  }
  std::size_t occupiedLeaves() const override { return count_; }
  std::size_t bytes() const override {
    return table_.capacity() * sizeof(Brick) + chunks_.size() * kBlocksPerChunk * sizeof(Block) +
           exact_.bytes();
  }

 private:
  struct Record {
    std::uint16_t u[3];  // position in the cell, (x - cell min) / 2r rounded down to 1/65536
    std::uint8_t cell;   // cell in the brick: x + 4 y + 16 z
    std::uint8_t exact;  // 1: the rounded position is not within E (never seen): always read back
    std::uint32_t id;    // insertion number: the exact point's index in exact_
  };
  static_assert(sizeof(Record) == 12);
  struct Block {
    Record r[5];
    std::uint32_t next = kNone;  // the brick's next older block
  };
  static_assert(sizeof(Block) == 64);
  struct Brick {
    std::uint64_t key = 0;    // packed brick + 1; 0 = empty
    std::uint64_t cells = 0;  // bit x + 4 y + 16 z: the cell holds points
    std::uint32_t head = kNone;
    std::uint32_t headCount = 0;  // records in the head block (the older blocks are full)
  };
  static constexpr std::size_t kBlocksPerChunk = 1 << 16;  // 4 MB: blocks never move

  Eigen::Vector3d scaled(const Eigen::Vector3d& p) const { return (p - options_.workspace.min) * inv_; }
  static Eigen::Array3i cellOf(const Eigen::Vector3d& s) { return s.array().floor().cast<int>(); }
  static std::uint64_t brickKey(const Eigen::Array3i& c) {
    return ((std::uint64_t(std::uint32_t(c.x() >> 2) & 0x1FFFFF) << 42) |
            (std::uint64_t(std::uint32_t(c.y() >> 2) & 0x1FFFFF) << 21) |
            std::uint64_t(std::uint32_t(c.z() >> 2) & 0x1FFFFF)) +
           1;
  }
  static int cellInBrick(const Eigen::Array3i& c) {
    return (c.x() & 3) | (c.y() & 3) << 2 | (c.z() & 3) << 4;
  }
  // The rounded point of a record of cell c: the same expression when storing and when comparing.
  Eigen::Vector3d rounded(const Eigen::Array3i& c, const std::uint16_t (&u)[3]) const {
    Eigen::Vector3d x;
    for (int k = 0; k < 3; ++k)
      x[k] = options_.workspace.min[k] + (double(c[k]) + (double(u[k]) + 0.5) / kSteps) * width_;
    return x;
  }
  // splitmix64's finaliser: every key bit reaches the low bits the mask keeps.
  std::size_t slotIndex(std::uint64_t key) const {
    key ^= key >> 30;
    key *= 0xBF58476D1CE4E5B9ull;
    key ^= key >> 27;
    key *= 0x94D049BB133111EBull;
    key ^= key >> 31;
    return static_cast<std::size_t>(key) & mask_;
  }
  Brick& find(std::uint64_t key) {
    std::size_t i = slotIndex(key);
    while (table_[i].key != 0 && table_[i].key != key) i = (i + 1) & mask_;
    return table_[i];
  }
  const Brick* lookup(std::uint64_t key) const {
    for (std::size_t i = slotIndex(key); table_[i].key != 0; i = (i + 1) & mask_)
      if (table_[i].key == key) return &table_[i];
    return nullptr;
  }
  void grow() {
    std::vector<Brick> old;
    old.swap(table_);
    table_.assign(old.size() * 2, Brick{});
    mask_ = table_.size() - 1;
    for (const Brick& b : old)
      if (b.key != 0) find(b.key) = b;
  }
  Block& block(std::uint32_t i) { return chunks_[i / kBlocksPerChunk][i % kBlocksPerChunk]; }
  const Block& block(std::uint32_t i) const { return chunks_[i / kBlocksPerChunk][i % kBlocksPerChunk]; }
  std::uint32_t newBlock(std::uint32_t next) {
    if (blocks_ == chunks_.size() * kBlocksPerChunk)
      chunks_.push_back(std::make_unique<Block[]>(kBlocksPerChunk));
    const auto i = static_cast<std::uint32_t>(blocks_++);
    block(i).next = next;
    return i;
  }

  void insert(const Eigen::Vector3d& p) {
    if (count_ >= std::size_t{kNone}) throw std::length_error("proximity memory: more than 2^32 points");
    const Eigen::Vector3d s = scaled(p);
    const Eigen::Array3i c = cellOf(s);
    Record r{};
    for (int k = 0; k < 3; ++k) {
      const double f = std::floor((s[k] - c[k]) * kSteps);
      r.u[k] = static_cast<std::uint16_t>(std::clamp(f, 0.0, kSteps - 1.0));
    }
    r.cell = static_cast<std::uint8_t>(cellInBrick(c));
    r.exact = (rounded(c, r.u) - p).cwiseAbs().maxCoeff() <= tolerance_ ? 0 : 1;
    r.id = static_cast<std::uint32_t>(count_++);
    if (2 * (bricks_ + 1) > table_.size()) grow();
    Brick& b = find(brickKey(c));
    if (b.key == 0) {
      b.key = brickKey(c);
      ++bricks_;
    }
    if (b.head == kNone || b.headCount == 5) {
      b.head = newBlock(b.head);  // the table does not move here
      b.headCount = 0;
    }
    block(b.head).r[b.headCount++] = r;
    b.cells |= std::uint64_t{1} << r.cell;
    exact_.push(p);
    recentCount_ = 0;
  }

  // nearAny(p), from the answers given since the last insertion when p is one of the last four points
  // asked about. The planner asks about a target when it pops it and again when it takes it, and the
  // target popped is often the neighbour it asked about last.
  bool remembered(const Eigen::Vector3d& p) const {
    for (int i = 0; i < recentCount_; ++i)
      if (std::memcmp(recent_[i].p.data(), p.data(), sizeof(double) * 3) == 0) return recent_[i].near;
    const bool near = nearAny(p);
    recent_[recentNext_] = {p, near};
    recentNext_ = (recentNext_ + 1) % 4;
    recentCount_ = std::min(recentCount_ + 1, 4);
    return near;
  }

  // Any stored point within r of p, among p's cell and, per axis, the neighbour across p's nearer face.
  bool nearAny(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d s = scaled(p);
    const Eigen::Array3i c = cellOf(s);
    Eigen::Array3i side;
    for (int k = 0; k < 3; ++k) side[k] = (s[k] - c[k]) < 0.5 ? -1 : 1;
    // The 8 cells, grouped by brick: at most 8 bricks, each with the mask of its wanted cells.
    std::uint64_t keys[8], wanted[8];
    Eigen::Array3i bases[8];
    int bricks = 0;
    for (int m = 0; m < 8; ++m) {
      const Eigen::Array3i q(c.x() + ((m & 1) ? side.x() : 0), c.y() + ((m & 2) ? side.y() : 0),
                             c.z() + ((m & 4) ? side.z() : 0));
      const std::uint64_t key = brickKey(q);
      int b = 0;
      while (b < bricks && keys[b] != key) ++b;
      if (b == bricks) {
        keys[b] = key;
        wanted[b] = 0;
        bases[b] = Eigen::Array3i(q.x() & ~3, q.y() & ~3, q.z() & ~3);
        ++bricks;
      }
      wanted[b] |= std::uint64_t{1} << cellInBrick(q);
    }
    std::uint32_t unsure[16];  // within delta of r: decided by the exact point afterwards
    int unsureCount = 0;
    for (int b = 0; b < bricks; ++b) {
      const Brick* brick = lookup(keys[b]);
      if (!brick || !(brick->cells & wanted[b])) continue;
      std::uint32_t n = brick->headCount;
      for (std::uint32_t i = brick->head; i != kNone; i = block(i).next, n = 5) {
        const Block& blk = block(i);
        for (std::uint32_t j = 0; j < n; ++j) {
          const Record& r = blk.r[j];
          if (!((wanted[b] >> r.cell) & 1)) continue;
          const Eigen::Array3i cell = bases[b] + Eigen::Array3i(r.cell & 3, (r.cell >> 2) & 3, r.cell >> 4);
          const double d2 = r.exact ? radius2_ : (rounded(cell, r.u) - p).squaredNorm();
          if (d2 < inside2_) return true;
          if (d2 > outside2_) continue;
          if (unsureCount == 16) {
            if ((exact_.at(r.id) - p).squaredNorm() < radius2_) return true;
          } else {
            unsure[unsureCount++] = r.id;
          }
        }
      }
    }
    for (int i = 0; i < unsureCount; ++i)
      if ((exact_.at(unsure[i]) - p).squaredNorm() < radius2_) return true;
    return false;
  }

  double radius2_, inv_, width_;
  double tolerance_ = 0.0;                 // E: how far a rounded point may lie from the exact one, mm
  double inside2_ = 0.0, outside2_ = 0.0;  // (r - delta)^2, (r + delta)^2
  std::vector<Brick> table_;
  std::size_t mask_ = 0, bricks_ = 0, count_ = 0, blocks_ = 0;
  std::vector<std::unique_ptr<Block[]>> chunks_;
  ExactPoints exact_;
  struct Answer {
    Eigen::Vector3d p;
    bool near = false;
  };
  mutable Answer recent_[4];  // the last answers since the last insertion
  mutable int recentCount_ = 0, recentNext_ = 0;
};

}  // namespace

std::unique_ptr<VisitedMemory> makeProximityMemory(const MemoryOptions& options) {
  return std::make_unique<ProximityMemory>(options);
}

}  // namespace csfa::internal
