#include "planner/internal/open_list.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace csfa::internal {

NearestSearch& nearestSearchMode() {
  static NearestSearch mode = NearestSearch::Indexed;
  return mode;
}

namespace {
constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::min();  // no entry (seqs go negative)

// Cell of a point in the open entries' grid, packed (21 bits per axis, offset to be positive).
std::uint64_t cellKey(const Eigen::Vector3d& p, double cell) {
  auto axis = [cell](double x) {
    return static_cast<std::uint64_t>(std::floor(x / cell) + double(1 << 20)) & 0x1fffff;
  };
  return axis(p.x()) | axis(p.y()) << 21 | axis(p.z()) << 42;
}
}  // namespace

// A uniform grid over every open entry's point, by uid: built over the open entries at the first
// indexed search, then kept up to date by push_back/push_front and kill(). A moved entry keeps its uid.
struct OpenList::Index {
  double cell = 1.0;  // mm
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  void add(const Eigen::Vector3d& p, std::uint32_t uid) { cells[cellKey(p, cell)].push_back(uid); }
  void remove(const Eigen::Vector3d& p, std::uint32_t uid) {
    std::vector<std::uint32_t>& v = cells[cellKey(p, cell)];
    const auto it = std::find(v.begin(), v.end(), uid);
    if (it != v.end()) {
      *it = v.back();
      v.pop_back();
    }
  }
};

OpenList::OpenList() = default;
OpenList::~OpenList() = default;
OpenList::OpenList(OpenList&&) noexcept = default;
OpenList& OpenList::operator=(OpenList&&) noexcept = default;

void OpenList::append(const Hypothesis& h, std::uint32_t uid) {
  slots_.push_back({h, uid, true});
  seqOfUid_[uid] = frontSeq_ + static_cast<std::int64_t>(slots_.size()) - 1;
  ++live_;
}

void OpenList::push_back(const Hypothesis& h) {
  const auto uid = static_cast<std::uint32_t>(points_.size());
  points_.push_back(h.point);
  seqOfUid_.push_back(kNoSlot);
  if (index_) index_->add(h.point, uid);
  append(h, uid);
}

void OpenList::push_front(const Hypothesis& h) {
  const auto uid = static_cast<std::uint32_t>(points_.size());
  points_.push_back(h.point);
  if (index_) index_->add(h.point, uid);
  slots_.push_front({h, uid, true});
  seqOfUid_.push_back(--frontSeq_);
  ++live_;
}

const Hypothesis& OpenList::back() const { return slots_.back().h; }

void OpenList::pop_back() {
  kill(frontSeq_ + static_cast<std::int64_t>(slots_.size()) - 1);
  trim();
}

void OpenList::kill(std::int64_t seq) {
  Slot& s = slotOf(seq);
  s.live = false;
  seqOfUid_[s.uid] = kNoSlot;
  if (index_) index_->remove(s.h.point, s.uid);
  --live_;
  ++dead_;
}

void OpenList::trim() {
  while (!slots_.empty() && !slots_.back().live) {
    slots_.pop_back();
    --dead_;
  }
  while (!slots_.empty() && !slots_.front().live) {
    slots_.pop_front();
    ++frontSeq_;
    --dead_;
  }
}

void OpenList::compact() {
  std::deque<Slot> kept;
  for (const Slot& s : slots_)
    if (s.live) kept.push_back(s);
  slots_.swap(kept);
  frontSeq_ = 0;
  dead_ = 0;
  for (std::size_t i = 0; i < slots_.size(); ++i) seqOfUid_[slots_[i].uid] = static_cast<std::int64_t>(i);
}

// The scan over the whole list, top to bottom, exactly as the shortest order first did it.
void OpenList::searchLinear(const Eigen::Vector3d& last,
                            const std::function<bool(const Eigen::Vector3d&)>& occupied,
                            std::vector<std::int64_t>& taken, std::int64_t& best) {
  double bestDistance = std::numeric_limits<double>::infinity();
  for (std::int64_t seq = frontSeq_ + static_cast<std::int64_t>(slots_.size()); seq-- > frontSeq_;) {
    const Slot& s = slotOf(seq);
    if (!s.live) continue;
    const double distance = (s.h.point - last).norm();
    if (!(distance < bestDistance)) continue;
    if (occupied(s.h.point)) {
      taken.push_back(seq);
      continue;
    }
    best = seq;
    bestDistance = distance;
  }
  std::reverse(taken.begin(), taken.end());
}

// The same answer without visiting the whole list. Going down from the top, every entry is a candidate
// until the first free one, T, at distance R; below T only entries nearer than R can be candidates
// (the running best is never farther than R), and the tree finds those. They are then visited in list
// order as the scan would visit them.
void OpenList::searchIndexed(const Eigen::Vector3d& last, double cell,
                             const std::function<bool(const Eigen::Vector3d&)>& occupied,
                             std::vector<std::int64_t>& taken, std::int64_t& best) {
  std::int64_t seq = frontSeq_ + static_cast<std::int64_t>(slots_.size());
  while (seq-- > frontSeq_) {
    const Slot& s = slotOf(seq);
    if (!s.live) continue;
    if (occupied(s.h.point)) {
      taken.push_back(seq);
      continue;
    }
    best = seq;
    break;
  }
  if (best == kNone) {
    std::reverse(taken.begin(), taken.end());
    return;
  }
  const Eigen::Vector3d& top = slotOf(best).h.point;
  if (!index_) {
    index_ = std::make_unique<Index>();
    index_->cell = cell;
    for (const Slot& s : slots_)
      if (s.live) index_->add(s.h.point, s.uid);
  }
  const double radius = (top - last).norm();
  std::vector<std::int64_t> candidates;
  auto consider = [&](std::uint32_t uid) {
    const std::int64_t s = seqOfUid_[uid];
    if (s != kNoSlot && s < best && (points_[uid] - last).norm() < radius) candidates.push_back(s);
  };
  const Eigen::Array3d lo = ((last.array() - radius) / index_->cell).floor();
  const Eigen::Array3d hi = ((last.array() + radius) / index_->cell).floor();
  const double cells = (hi - lo + 1.0).prod();
  if (cells > double(live_)) {  // a ball wider than the list: the list itself is shorter to go through
    for (const Slot& s : slots_)
      if (s.live) consider(s.uid);
  } else {
    for (double x = lo.x(); x <= hi.x(); ++x)
      for (double y = lo.y(); y <= hi.y(); ++y)
        for (double z = lo.z(); z <= hi.z(); ++z) {
          const Eigen::Vector3d centre = (Eigen::Vector3d(x, y, z).array() + 0.5) * index_->cell;
          const auto it = index_->cells.find(cellKey(centre, index_->cell));
          if (it != index_->cells.end())
            for (const std::uint32_t uid : it->second) consider(uid);
        }
  }
  std::sort(candidates.begin(), candidates.end(), std::greater<>());
  double bestDistance = radius;
  for (const std::int64_t s : candidates) {
    const Slot& slot = slotOf(s);
    const double distance = (slot.h.point - last).norm();
    if (!(distance < bestDistance)) continue;
    if (occupied(slot.h.point)) {
      taken.push_back(s);
      continue;
    }
    best = s;
    bestDistance = distance;
  }
  std::sort(taken.begin(), taken.end());
}

std::vector<Hypothesis> OpenList::moveNearestFreeToTop(
    const Eigen::Vector3d& last, double cell, const std::function<bool(const Eigen::Vector3d&)>& occupied) {
  std::vector<std::int64_t> taken;
  std::int64_t best = kNone;
  if (nearestSearchMode() == NearestSearch::Linear)
    searchLinear(last, occupied, taken, best);
  else
    searchIndexed(last, cell, occupied, taken, best);
  std::vector<Hypothesis> dropped;
  dropped.reserve(taken.size());
  for (const std::int64_t seq : taken) {
    dropped.push_back(slotOf(seq).h);
    kill(seq);
  }
  if (best != kNone) moveToTop(best);
  trim();
  if (dead_ > live_ + 4096) compact();
  return dropped;
}

void OpenList::moveToTop(std::int64_t seq) {
  Slot& s = slotOf(seq);
  s.live = false;  // moved, not dropped: its point stays in the grid
  --live_;
  ++dead_;
  append(s.h, s.uid);
}

bool OpenList::moveBestNearToTop(const Eigen::Vector3d& last, double nearest, double slack,
                                 const std::function<bool(const Eigen::Vector3d&)>& occupied,
                                 const Score& score) {
  const double radius = nearest + slack;
  std::int64_t best = kNone;
  double bestScore = 0, bestDistance = 0;
  auto consider = [&](std::int64_t seq) {
    const Slot& s = slotOf(seq);
    const double distance = (s.h.point - last).norm();
    if (!(distance <= radius) || occupied(s.h.point)) return;
    const double v = score(s.h);
    if (best == kNone || v < bestScore ||
        (v == bestScore && (distance < bestDistance || (distance == bestDistance && seq > best)))) {
      best = seq;
      bestScore = v;
      bestDistance = distance;
    }
  };
  Eigen::Array3d lo = Eigen::Array3d::Zero(), hi = Eigen::Array3d::Zero();
  if (index_) {
    lo = ((last.array() - radius) / index_->cell).floor();
    hi = ((last.array() + radius) / index_->cell).floor();
  }
  if (nearestSearchMode() == NearestSearch::Linear || !index_ || (hi - lo + 1.0).prod() > double(live_)) {
    for (std::int64_t seq = frontSeq_ + static_cast<std::int64_t>(slots_.size()); seq-- > frontSeq_;)
      if (slotOf(seq).live) consider(seq);
  } else {
    for (double x = lo.x(); x <= hi.x(); ++x)
      for (double y = lo.y(); y <= hi.y(); ++y)
        for (double z = lo.z(); z <= hi.z(); ++z) {
          const Eigen::Vector3d centre = (Eigen::Vector3d(x, y, z).array() + 0.5) * index_->cell;
          const auto it = index_->cells.find(cellKey(centre, index_->cell));
          if (it == index_->cells.end()) continue;
          for (const std::uint32_t uid : it->second)
            if (seqOfUid_[uid] != kNoSlot) consider(seqOfUid_[uid]);
        }
  }
  if (best == kNone) return false;
  moveToTop(best);
  trim();
  if (dead_ > live_ + 4096) compact();
  return true;
}

}  // namespace csfa::internal
