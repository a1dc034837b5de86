#pragma once
// The CSFA planner's open list: a stack (push_back / back / pop_back) with a bottom (push_front), as a
// std::deque of hypotheses was, plus the shortest order's search for the free open hypothesis nearest
// to a position (CsfaPlanner::State::nearestToTop), answered through a uniform grid over the open
// entries' points (built at the first search, then updated by every push and removal).
//
// Entries carry increasing sequence numbers from bottom to top. Moving an entry to the top leaves a
// dead slot behind and appends it again; dropping an entry kills its slot. Dead slots are skipped and
// compacted away once they outnumber the live ones, so the stack order of the live entries is exactly
// that of the deque the list replaces.
//
// Storage: 12 bytes per entry. After deriveFrom(points, normals, d), an entry pushed from point j at
// p_j + d * dir with the normal n_j, dir one of +-x, +-y of n_j's tangent frame or +-(n_j x x),
// +-(n_j x y) (the lifo and scanline neighbours), is kept as (j, dir) and rebuilt when read; the check
// that rebuilding gives the pushed point and normal bit for bit is made when it is pushed. Any other
// entry (the start, a --prefer row, no deriveFrom) is kept whole in a side table whose slots are reused.
#include <Eigen/Core>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "csfa/planner/planner.h"

namespace csfa::internal {

// How moveNearestFreeToTop searches: through the k-d tree, or by the scan over the whole list it
// replaced (kept as the reference the tests compare with, entry for entry).
enum class NearestSearch { Indexed, Linear };
// Process-wide choice for new searches; default Indexed. For the equivalence tests.
NearestSearch& nearestSearchMode();

class OpenList {
 public:
  OpenList();
  ~OpenList();
  OpenList(OpenList&&) noexcept;
  OpenList& operator=(OpenList&&) noexcept;

  // Entries hypothesised from points[j] (the planner's points and normals, which must outlive the list
  // and only grow) at a step of `step` mm are stored as (j, direction).
  void deriveFrom(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                  double step);
  // The tangent frame of points[parent] (tangentFrame(normals[parent]), as the planner has just computed
  // it for its pushes), so that deriving that parent's entries does not compute it again.
  void knownFrame(std::int64_t parent, const Eigen::Vector3d& x, const Eigen::Vector3d& y);
  void push_back(const Hypothesis& h);
  void push_front(const Hypothesis& h);
  Hypothesis back() const;  // the top; the list must not be empty
  void pop_back();
  bool empty() const { return live_ == 0; }
  // Live entries kept whole (not derived from a parent point and a direction).
  std::size_t explicitEntries() const { return explicit_.size() - freeExplicit_.size(); }
  std::size_t size() const { return live_; }

  // The shortest order's step. Going down from the top, an entry is a candidate while it is nearer to
  // `last` than the nearest free one above it; a candidate for which `occupied` holds is taken, the
  // nearest free one (the topmost of equally near ones) is moved to the top. Returns the taken entries,
  // bottom first, which leave the list; the others keep their order. `cell` is the grid's cell width
  // (mm, > 0), taken at the first call.
  std::vector<Hypothesis> moveNearestFreeToTop(const Eigen::Vector3d& last, double cell,
                                               const std::function<bool(const Eigen::Vector3d&)>& occupied);

  // A choice among the free open entries near `last`: every live entry within `slack` (mm) of the
  // nearest free one's distance R, for which `occupied` does not hold, is a candidate; the one with the
  // least (score, distance, depth from the top) is moved to the top. Nothing is dropped. Returns false
  // when no entry is free within R + slack (the list is then unchanged). The score sees the entry only.
  using Score = std::function<double(const Hypothesis&)>;
  bool moveBestNearToTop(const Eigen::Vector3d& last, double nearest, double slack,
                         const std::function<bool(const Eigen::Vector3d&)>& occupied, const Score& score);

 private:
  struct Slot {
    std::uint32_t ref = 0;       // derived: the parent point's index; explicit: index into explicit_
    std::uint32_t uid = kNoUid;  // index of its point in points_ (kept when the entry moves); once
                                 // the grid exists
    std::uint8_t code = 0;       // direction (derived) or kExplicit
    bool live = true;
  };
  struct Frame {
    std::int64_t parent = -1;
    Eigen::Vector3d x, y;  // tangentFrame(normals[parent])
  };
  static constexpr std::uint32_t kNoUid = UINT32_MAX;
  static constexpr std::uint8_t kExplicit = 8;
  struct Index;
  Slot& slotOf(std::int64_t seq) { return slots_[static_cast<std::size_t>(seq - frontSeq_)]; }
  const Slot& slotOf(std::int64_t seq) const { return slots_[static_cast<std::size_t>(seq - frontSeq_)]; }
  Slot encode(const Hypothesis& h);
  Hypothesis at(const Slot& s) const;
  Eigen::Vector3d pointOf(const Slot& s) const;
  const Frame& frameOf(std::uint32_t parent) const;
  Eigen::Vector3d derived(std::uint32_t parent, std::uint8_t code) const;
  void likelyCodes(std::uint32_t parent, const Eigen::Vector3d& point, std::uint8_t (&codes)[2]) const;
  void index(Slot& s, std::int64_t seq);  // gives s a uid and puts it in the grid, when there is one
  void append(Slot s);
  void kill(std::int64_t seq);  // the slot leaves the list (and the tree)
  void trim();                  // dead slots off both ends
  void compact();
  void moveToTop(std::int64_t seq);
  // The search itself, both ways: taken sequence numbers ascending, and the chosen one (or, when none
  // is free, left as it was).
  void searchLinear(const Eigen::Vector3d& last, const std::function<bool(const Eigen::Vector3d&)>& occupied,
                    std::vector<std::int64_t>& taken, std::int64_t& best);
  void searchIndexed(const Eigen::Vector3d& last, double cell,
                     const std::function<bool(const Eigen::Vector3d&)>& occupied,
                     std::vector<std::int64_t>& taken, std::int64_t& best);

  std::deque<Slot> slots_;
  std::int64_t frontSeq_ = 0;  // sequence number of slots_.front()
  std::size_t live_ = 0, dead_ = 0;
  const std::vector<Eigen::Vector3d>* parentPoints_ = nullptr;   // deriveFrom's
  const std::vector<Eigen::Vector3d>* parentNormals_ = nullptr;  // deriveFrom's
  double step_ = 0.0;
  // By parent % kFrames: the recent parents' frames. 256 rather than 64 catch most of the parents a
  // depth-first fill comes back to (the planner alone 5 % faster on the bowl and the plate, bench/).
  static constexpr std::size_t kFrames = 256;
  mutable Frame frames_[kFrames];
  std::vector<Hypothesis> explicit_;                  // the entries not derived
  std::vector<std::uint32_t> freeExplicit_;           // slots of explicit_ to reuse
  std::vector<Eigen::Vector3d> points_;               // by uid: every point pushed since the grid exists
  std::vector<std::int64_t> seqOfUid_;                // by uid: the live slot holding it, or kNoSlot
  std::unique_ptr<Index> index_;                      // built at the first indexed search
  static constexpr std::int64_t kNoSlot = INT64_MIN;  // sequence numbers go negative (push_front)
};

}  // namespace csfa::internal
