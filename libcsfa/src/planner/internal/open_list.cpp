#include "planner/internal/open_list.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "csfa/geometry/tangent_frame.h"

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

namespace {
bool sameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}
}  // namespace

void OpenList::deriveFrom(const std::vector<Eigen::Vector3d>& points,
                          const std::vector<Eigen::Vector3d>& normals, double step) {
  parentPoints_ = &points;
  parentNormals_ = &normals;
  step_ = step;
  for (Frame& f : frames_) f.parent = -1;
}

const OpenList::Frame& OpenList::frameOf(std::uint32_t parent) const {
  Frame& f = frames_[parent % kFrames];
  if (f.parent != std::int64_t{parent}) {
    const TangentFrame t = tangentFrame((*parentNormals_)[parent]);
    f = {std::int64_t{parent}, t.x, t.y};
  }
  return f;
}

void OpenList::knownFrame(std::int64_t parent, const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  if (parent >= 0 && parent < std::int64_t{kNoUid})
    frames_[static_cast<std::uint64_t>(parent) % kFrames] = {parent, x, y};
}

// The neighbour `code` of point `parent`, computed as the planner computes it: p + d * dir.
Eigen::Vector3d OpenList::derived(std::uint32_t parent, std::uint8_t code) const {
  const Frame& f = frameOf(parent);
  const Eigen::Vector3d& n = (*parentNormals_)[parent];
  Eigen::Vector3d dir;
  switch (code >> 1) {
    case 0:
      dir = f.x;
      break;
    case 1:
      dir = f.y;
      break;
    case 2:
      dir = n.cross(f.x);
      break;
    default:
      dir = n.cross(f.y);
      break;
  }
  if (!(code & 1)) dir = -dir;
  return (*parentPoints_)[parent] + step_ * dir;
}

// The two codes whose direction lies along the step from the parent to `point`: +-x or +-y of the
// parent's frame, whichever the step is more nearly along, then the same direction as +-(n x y) or
// +-(n x x) (n x x = y and n x y = -x up to rounding).
void OpenList::likelyCodes(std::uint32_t parent, const Eigen::Vector3d& point,
                           std::uint8_t (&codes)[2]) const {
  const Frame& f = frameOf(parent);
  const Eigen::Vector3d move = point - (*parentPoints_)[parent];
  const double a = move.dot(f.x), b = move.dot(f.y);
  if (std::abs(a) >= std::abs(b)) {
    codes[0] = a > 0.0 ? 1 : 0;  // +x, -x
    codes[1] = a > 0.0 ? 6 : 7;  // -(n x y), +(n x y)
  } else {
    codes[0] = b > 0.0 ? 3 : 2;  // +y, -y
    codes[1] = b > 0.0 ? 5 : 4;  // +(n x x), -(n x x)
  }
}

OpenList::Slot OpenList::encode(const Hypothesis& h) {
  if (parentPoints_ && h.parent >= 0 && static_cast<std::uint64_t>(h.parent) < parentPoints_->size() &&
      static_cast<std::uint64_t>(h.parent) < kNoUid) {
    const auto parent = static_cast<std::uint32_t>(h.parent);
    if (sameBits(h.normal, (*parentNormals_)[parent])) {
      // The codes along the step are tried first (one of them nearly always rebuilds the point), then
      // every other code, so an entry is derived whenever any code rebuilds it bit for bit.
      std::uint8_t likely[2];
      likelyCodes(parent, h.point, likely);
      for (const std::uint8_t code : likely)
        if (sameBits(derived(parent, code), h.point)) return {parent, kNoUid, code, true};
      for (std::uint8_t code = 0; code < kExplicit; ++code)
        if (code != likely[0] && code != likely[1] && sameBits(derived(parent, code), h.point))
          return {parent, kNoUid, code, true};
    }
  }
  std::uint32_t i = 0;
  if (!freeExplicit_.empty()) {
    i = freeExplicit_.back();
    freeExplicit_.pop_back();
    explicit_[i] = h;
  } else {
    i = static_cast<std::uint32_t>(explicit_.size());
    explicit_.push_back(h);
  }
  return {i, kNoUid, kExplicit, true};
}

Eigen::Vector3d OpenList::pointOf(const Slot& s) const {
  return s.code == kExplicit ? explicit_[s.ref].point : derived(s.ref, s.code);
}

Hypothesis OpenList::at(const Slot& s) const {
  if (s.code == kExplicit) return explicit_[s.ref];
  return {derived(s.ref, s.code), (*parentNormals_)[s.ref], std::int64_t{s.ref}};
}

void OpenList::index(Slot& s, std::int64_t seq) {
  if (!index_) return;
  s.uid = static_cast<std::uint32_t>(points_.size());
  points_.push_back(pointOf(s));
  seqOfUid_.push_back(seq);
  index_->add(points_.back(), s.uid);
}

void OpenList::append(Slot s) {
  s.live = true;
  const std::int64_t seq = frontSeq_ + static_cast<std::int64_t>(slots_.size());
  if (s.uid == kNoUid)
    index(s, seq);
  else
    seqOfUid_[s.uid] = seq;
  slots_.push_back(s);
  ++live_;
}

void OpenList::push_back(const Hypothesis& h) { append(encode(h)); }

void OpenList::push_front(const Hypothesis& h) {
  Slot s = encode(h);
  index(s, frontSeq_ - 1);
  slots_.push_front(s);
  --frontSeq_;
  ++live_;
}

Hypothesis OpenList::back() const { return at(slots_.back()); }

void OpenList::pop_back() {
  kill(frontSeq_ + static_cast<std::int64_t>(slots_.size()) - 1);
  trim();
}

void OpenList::kill(std::int64_t seq) {
  Slot& s = slotOf(seq);
  s.live = false;
  if (s.uid != kNoUid) {
    seqOfUid_[s.uid] = kNoSlot;
    index_->remove(points_[s.uid], s.uid);
  }
  if (s.code == kExplicit) freeExplicit_.push_back(s.ref);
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
  for (std::size_t i = 0; i < slots_.size(); ++i)
    if (slots_[i].uid != kNoUid) seqOfUid_[slots_[i].uid] = static_cast<std::int64_t>(i);
}

// The scan over the whole list, top to bottom, exactly as the shortest order first did it.
void OpenList::searchLinear(const Eigen::Vector3d& last,
                            const std::function<bool(const Eigen::Vector3d&)>& occupied,
                            std::vector<std::int64_t>& taken, std::int64_t& best) {
  double bestDistance = std::numeric_limits<double>::infinity();
  for (std::int64_t seq = frontSeq_ + static_cast<std::int64_t>(slots_.size()); seq-- > frontSeq_;) {
    const Slot& s = slotOf(seq);
    if (!s.live) continue;
    const Eigen::Vector3d point = pointOf(s);
    const double distance = (point - last).norm();
    if (!(distance < bestDistance)) continue;
    if (occupied(point)) {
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
    if (occupied(pointOf(s))) {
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
  const Eigen::Vector3d top = pointOf(slotOf(best));
  if (!index_) {
    index_ = std::make_unique<Index>();
    index_->cell = cell;
    for (std::size_t i = 0; i < slots_.size(); ++i)
      if (slots_[i].live) index(slots_[i], frontSeq_ + static_cast<std::int64_t>(i));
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
      if (s.live) consider(s.uid);  // every live slot has a uid once the grid exists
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
    const Eigen::Vector3d& point = points_[slotOf(s).uid];
    const double distance = (point - last).norm();
    if (!(distance < bestDistance)) continue;
    if (occupied(point)) {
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
    dropped.push_back(at(slotOf(seq)));
    kill(seq);
  }
  if (best != kNone) moveToTop(best);
  trim();
  if (dead_ > live_ + 4096) compact();
  return dropped;
}

void OpenList::moveToTop(std::int64_t seq) {
  Slot& s = slotOf(seq);
  s.live = false;  // moved, not dropped: its point stays in the grid, its explicit entry is kept
  --live_;
  ++dead_;
  append(s);
}

bool OpenList::moveBestNearToTop(const Eigen::Vector3d& last, double nearest, double slack,
                                 const std::function<bool(const Eigen::Vector3d&)>& occupied,
                                 const Score& score) {
  const double radius = nearest + slack;
  std::int64_t best = kNone;
  double bestScore = 0, bestDistance = 0;
  auto consider = [&](std::int64_t seq) {
    const Hypothesis h = at(slotOf(seq));
    const double distance = (h.point - last).norm();
    if (!(distance <= radius) || occupied(h.point)) return;
    const double v = score(h);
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
