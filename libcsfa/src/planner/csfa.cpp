#include "csfa/planner/csfa.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <unordered_map>

#include "csfa/error.h"
#include "csfa/geometry/tangent_frame.h"
#include "csfa/planner/online_curvature.h"
#include "memory/internal/address_space.h"
#include "planner/internal/crease_retry.h"
#include "planner/internal/open_list.h"

namespace csfa {

AliasRule parseAliasRule(const std::string& name) {
  if (name == "consuming") return AliasRule::Consuming;
  if (name == "literal") return AliasRule::Literal;
  throw ParameterError("alias_rule", "unknown rule '" + name + "' (expected consuming or literal)");
}

std::string toString(AliasRule rule) { return rule == AliasRule::Literal ? "literal" : "consuming"; }

ProbeOrder parseProbeOrder(const std::string& name) {
  if (name == "lifo") return ProbeOrder::Lifo;
  if (name == "scanline") return ProbeOrder::Scanline;
  if (name == "shortest") return ProbeOrder::Shortest;
  throw ParameterError("order", "unknown order '" + name + "' (expected lifo, scanline or shortest)");
}

std::string toString(ProbeOrder order) {
  switch (order) {
    case ProbeOrder::Scanline:
      return "scanline";
    case ProbeOrder::Shortest:
      return "shortest";
    default:
      return "lifo";
  }
}

namespace {
// A cell size (leaf width or exclusion radius) named `key`: positive, finite, and within a factor 100
// of the step either way.
void checkCell(const std::string& key, const std::string& what, double cell, double step) {
  if (!(cell > 0.0) || !std::isfinite(cell))
    throw ParameterError(key, what + " must be a positive number of mm, got " + formatNumber(cell));
  if (cell < 0.01 * step)
    throw ParameterError(key, what + " " + formatNumber(cell) + " mm is absurd for step " +
                                  formatNumber(step) + " mm (less than a hundredth of a step)");
  if (cell > 100.0 * step)
    throw ParameterError(key, what + " " + formatNumber(cell) + " mm is absurd for step " +
                                  formatNumber(step) + " mm (more than 100 steps)");
}

// The saddle, parallel and staggered rows keep to a lattice of rows: only where each probe consumes at
// least a square of it, a leaf or ball of d / sqrt(2) or more (the --online default). A smaller leaf
// (Eq. (3)'s on curved parts, 1.7 mm for the saddle at d = 3) keeps two to three readings per d x d
// square; its rows are no lattice to keep consistent.
constexpr double kLatticeCellPerStep = 0.70710678118654752;

// A rule that keeps the rows on a lattice (`option`) needs its cell: a leaf or ball of at least d/sqrt(2).
void requireLatticeCell(const CsfaOptions& o, const std::string& option) {
  const double cell = o.memory == MemoryBackend::Proximity ? o.exclusionRadius : o.leafWidth;
  if (cell < (kLatticeCellPerStep - 1e-9) * o.step)
    throw ParameterError(option, "needs a leaf or exclusion radius of at least d/sqrt(2) (--online's), got " +
                                     formatNumber(cell) + " mm at d = " + formatNumber(o.step) + " mm");
}
}  // namespace

void validate(const RowRules& r) {
  if (r.prefer && r.order == ProbeOrder::Lifo)
    throw ParameterError("prefer", "applies to --order scanline or shortest, not lifo");
  if (r.armRows && r.order != ProbeOrder::Shortest)
    throw ParameterError("arm_rows", "applies to --order shortest, not " + toString(r.order));
  if (r.armRows && r.prefer)
    throw ParameterError("arm_rows", "the rows keep to --prefer and do not turn; give one of the two");
  if (r.parallelRows && r.order != ProbeOrder::Shortest)
    throw ParameterError("parallel_rows", "applies to --order shortest, not " + toString(r.order));
  if (r.parallelRows && r.prefer)
    throw ParameterError("parallel_rows", "the rows already keep to --prefer; give one of the two");
  if (r.staggerRows && r.order != ProbeOrder::Shortest)
    throw ParameterError("stagger_rows", "applies to --order shortest, not " + toString(r.order));
  if (r.staggerRows && r.retries)
    throw ParameterError("stagger_rows",
                         "not with crease retries: their shorter and tilted readings seed points off the "
                         "staggered lattice, and the scan takes more probes, not fewer");
}

void validate(const CsfaOptions& o) {
  if (!(o.step > 0.0 && o.step <= 1000.0))
    throw ParameterError("step", "must be in (0, 1000] mm, got " + formatNumber(o.step));
  if (o.memory == MemoryBackend::Proximity)
    checkCell("exclusion_radius", "the exclusion radius", o.exclusionRadius, o.step);
  else
    checkCell("leaf", "the leaf width", o.leafWidth, o.step);
  if (o.workspace.empty() || !o.workspace.min.allFinite() || !o.workspace.max.allFinite())
    throw ParameterError("reach", "the workspace box is empty or not finite");
  if (o.prefer && (!o.prefer->allFinite() || !(o.prefer->norm() > 0.0)))
    throw ParameterError("prefer", "must be a finite non-zero direction");
  if (o.rowsAcross && (!o.rowsAcross->allFinite() || !(o.rowsAcross->norm() > 0.0)))
    throw ParameterError("rows_across", "must be a finite non-zero direction");
  validate(
      RowRules{o.order, o.prefer.has_value(), o.armRows, o.parallelRows, o.staggerRows, o.retry.enabled});
  if (o.parallelRows) requireLatticeCell(o, "parallel_rows");
  if (o.staggerRows) requireLatticeCell(o, "stagger_rows");
  validate(o.retry);
}

namespace {
constexpr std::size_t kLiteralDefaultBudget = 20'000'000;
// Probes the result vectors reserve address space for up front (see memory/internal/address_space.h):
// 2^24 probes (a 40-byte record, a point, a normal and a curvature each): about 1.6 GB of address space and
// no physical memory until written.
constexpr std::size_t kReservedProbes = std::size_t{1} << 24;

// Leaf grid phase. PCL centres its leaf grid on the box it is given, so with a workspace symmetric
// about a part's plane (the default box is the mesh box grown evenly) a leaf boundary falls exactly on
// a flat face and sensor noise splits that face's points between two layers of leaves, which then fail
// to alias (over-sampling 1.36 instead of 0.92 on the flat plate). The memory's box is the workspace
// grown by one leaf and shifted by a fixed irrational fraction of a leaf per axis (sqrt5-2, sqrt2-1,
// sqrt3-1), so no face at a round coordinate lies on a leaf boundary.
Aabb memoryBox(const Aabb& workspace, double w) {
  const Eigen::Vector3d phase(0.2360679774997897, 0.4142135623730950, 0.7320508075688772);
  Aabb box = workspace.grown(w);
  box.min += phase * w;
  box.max += phase * w;
  return box;
}
}  // namespace

namespace {
// Saddle rows (shortest only, without --prefer). Where the surface bends one way along the rows and the
// other way across them (negative Gaussian curvature: a saddle, the inside of a torus), rows that follow
// the tangent frame's axes bend away from one another, and the lattice of rows tears into seams that
// take extra probes. There each row keeps to a plane section instead, the plane normal to the across
// direction where the ground first measured saddle-shaped (inherited from row to row), and the one-step
// frontier override does not take a candidate more than half a step ahead across the row, so that the
// next row is laid beside this one, not ahead of it. Where the normal lies within acos(0.9) of the
// plane's normal the section's tangent is poor and the row follows the frame. Elsewhere (plates, bowls,
// spheres, cylinders: no curvatures of opposite signs beyond the noise) the rows are as before.
//
// Each row frame carries the normal curvature (Rodrigues along the chord of the step) smoothed over the
// steps along the rows and, separately, over the row changes. The ground is saddle-shaped where the two
// have opposite signs and both exceed kSaddleCurvature and three standard deviations of their
// smoothing's noise, estimated from the steps' residuals against the smoothed values over the scan so
// far; the first kNoiseSamples residuals only estimate it.
constexpr double kCurvatureSmoothing = 0.25;    // weight of each new step in the smoothed curvatures
constexpr double kSaddleCurvature = 1.0 / 500;  // 1/mm: flatter is not worth a plane section
constexpr std::size_t kNoiseSamples = 32;
constexpr double kSectionMaxNormal = 0.9;  // |section . n| beyond which the section's tangent is poor
constexpr double kAheadPerStep = 0.5;      // the override's bound ahead across a saddle row, steps
// Only with a leaf or ball of at least kLatticeCellPerStep d (above).

// The scanline orders' row directions at a point: t along the row (the direction of travel) and
// c = +-(n x t) across it, towards the rows still to come.
struct RowFrame {
  Eigen::Vector3d t, c;
  bool extension = false;  // reached against the parent's travel: a row reaching beyond its start
  std::uint32_t row = 0;   // which row (a new one at every row change): index into State::rowStarts
  // Shortest only: the normal curvatures measured along the rows and across them, each smoothed over
  // the steps taken that way (1/mm; NaN until one was), and the plane section the row keeps to on
  // saddle-shaped ground (index into State::sections; kNoSection: rows follow the tangent frame).
  float kAlong = std::numeric_limits<float>::quiet_NaN();
  float kAcross = std::numeric_limits<float>::quiet_NaN();
  std::int32_t section = -1;
};
constexpr std::int32_t kNoSection = -1;

// `v` in the plane normal to unit `n`, unit; nothing when it is (nearly) along n.
std::optional<Eigen::Vector3d> inPlane(const Eigen::Vector3d& v, const Eigen::Vector3d& n) {
  const Eigen::Vector3d u = v - v.dot(n) * n;
  if (!(u.norm() > 1e-6 * v.norm())) return std::nullopt;
  return u.normalized();
}

// The row frame of a new point with unit normal n and Gram-Schmidt frame f, kept consistent with the
// parent's row frame rather than with f, whose x and y swap or flip where the basis vector with the
// smallest normal component changes. `ref` holds the travel and cross directions the point inherits:
// the parent's after a step along the row, the travel reversed after a row change (boustrophedon).
// The row axis is --prefer projected into the tangent plane when given, otherwise the frame axis
// nearest the inherited travel, so that the four neighbours are exactly lifo's.
// On saddle-shaped ground (`section`, the normal of the plane the rows keep to, not nearly along n) the
// row axis is the tangent of that plane section instead.
RowFrame rowFrame(const Eigen::Vector3d& n, const TangentFrame& f, const RowFrame& ref,
                  const std::optional<Eigen::Vector3d>& prefer, const Eigen::Vector3d* section) {
  std::optional<Eigen::Vector3d> axis = prefer ? inPlane(*prefer, n) : std::nullopt;
  if (!axis && section) axis = inPlane(n.cross(*section), n);
  if (!axis) {
    const std::optional<Eigen::Vector3d> t = inPlane(ref.t, n);
    const Eigen::Vector3d a = t.value_or(f.x);
    axis = std::abs(a.dot(f.x)) >= std::abs(a.dot(f.y)) ? f.x : f.y;
  }
  RowFrame r;
  r.t = axis->dot(ref.t) < 0.0 ? Eigen::Vector3d(-*axis) : *axis;
  r.c = n.cross(r.t);
  if (r.c.dot(ref.c) < 0.0) r.c = -r.c;
  r.extension = ref.extension;
  r.kAlong = ref.kAlong;
  r.kAcross = ref.kAcross;
  r.section = ref.section;
  return r;
}

// The shortest order's first row (CsfaOptions::rowsAcross): along the frame axis more nearly
// perpendicular to `across` when given, else along f.y, the axis lifo's stack runs along (its +y is
// pushed last). f.y keeps the coordinate of the frame's basis vector constant to first order, so rows are
// near plane sections and the next row lies a step beside them rather than drifting towards them.
RowFrame firstRow(const Eigen::Vector3d& n, const TangentFrame& f,
                  const std::optional<Eigen::Vector3d>& across) {
  const bool alongX = across && std::abs(f.x.dot(*across)) < std::abs(f.y.dot(*across));
  const Eigen::Vector3d t = alongX ? f.x : f.y;
  return {t, n.cross(t)};
}

// What a point hypothesised from a parent with row frame `p` by the step `move` inherits, and whether
// that step changed rows.
RowFrame inherit(const RowFrame& p, const Eigen::Vector3d& move, bool& rowChange) {
  rowChange = std::abs(move.dot(p.c)) > std::abs(move.dot(p.t));
  RowFrame r = p;
  if (rowChange) {
    r.t = -p.t;
    r.c = move.dot(p.c) < 0.0 ? Eigen::Vector3d(-p.c) : p.c;
    r.extension = false;
  } else {
    const bool back = move.dot(p.t) < 0.0;
    r.t = back ? Eigen::Vector3d(-p.t) : p.t;
    r.extension = p.extension || back;
  }
  return r;
}

constexpr double kDegree = 0.017453292519943295;  // rad

// The shortest order looks for a nearer open hypothesis whenever the top of the stack is more than one
// step away (d, with 1 % for chords on curved parts), and chooses among those within d/4 of the nearest.
constexpr double kOneStepPerStep = 1.01;
// Parallel rows (CsfaOptions::parallelRows). Each row's travel is the tangent frame axis nearest its
// parent's, so on curved ground the rows turn with the frame and drift towards one another; where they
// meet, rows are cut short and the leftovers fetched later. With parallel rows every row instead runs
// along the first row's travel t0 projected into its tangent plane (the field --prefer gives, with t0
// for the direction), and the rows stay apart. Not where |t0 . n| >= kSectionMaxNormal: there the
// projection is short and the reading's noise would turn it. Not within 2 degrees of the frame axis
// either (flat ground): there the frame's axis is kept, as without the rule, so that plates scan as
// before. With a robot t0 is made level, and the turned rows (flatterRows) take the turned travel.
constexpr double kParallelSnap = 0.99939082701909576;  // cos 2 deg
// Arm rows (CsfaOptions::armRows). With a robot in the loop, the arm's motion time of each step is
// known (noteMove). At the first row change the step across the rows, just taken, is compared with the
// first row's steps: when it cost the arm less than kArmCheaper of their mean (over at least kArmMoves
// of them), every row frame turns a quarter turn, as the flatter rows turn them, so that the rows run
// the way the arm moves faster (on a bowl with the arm on one side, up its walls the wrist passes
// near its singularity; round them it does not).
constexpr double kArmCheaper = 0.8;
constexpr std::size_t kArmMoves = 8;
// Staggered rows (CsfaOptions::staggerRows). The rows lie kStaggerAcross d apart rather than d, and each
// row's points sit half a step along from the last row's: a point's targets across are
// p +- kStaggerAcross d c + d/2 t. Whichever way t points, those land on the same staggered lattice, so
// rows reached from either side agree. Its triangles (d along, kStaggerAcross d across, half a step
// shifted) have a circumradius of 0.704 d, under the d/sqrt(2) of the d x d square's centre: no surface
// point between the rows lies farther from a probe than on lifo's lattice, with 1/kStaggerAcross of its
// probes. Beside an edge along the rows the last row may stop up to kStaggerAcross d short of it (the
// next one read nothing), a wider strip than the square lattice's d. The step across is
// sqrt(kStaggerAcross^2 + 1/4) d = 1.30 d, which the one-step override counts as one step. Not with
// crease retries (validate()): their shorter and tilted readings seed points off the lattice, whose
// own staggered targets are then free beside it, and the scan takes more probes, not fewer.
constexpr double kStaggerAcross = 1.2;
constexpr double kStaggerStepPerStep = 1.3127;  // sqrt(1.2^2 + 1/4) = 1.2997 steps across, with 1 % for
                                                // chords (kOneStepPerStep)
constexpr double kNearSlackPerStep = 0.25;
constexpr double kKeepTop = 5.0;  // above any count of the four neighbours
// A row closes on its start when the step after its last point lands within a step of its first and it
// has at least this many points (fewer is a stub, whose start lies beside its end anyway).
constexpr std::size_t kClosedRowPoints = 3;

// Targets of the probes that returned no data, in a hash grid of cells one step wide: the shortest
// order counts a neighbour within a step of one as not free (planner/csfa.h). A wrapped cell index only
// adds candidates: the distance test is exact.
class NoDataTargets {
 public:
  explicit NoDataTargets(double cell = 1.0) : cell_(cell) {}
  void add(const Eigen::Vector3d& p) { cells_.emplace(key((p / cell_).array().floor()), p); }
  // Whether a target lies within r <= the cell width of q: the cells the ball meets, at most two per axis.
  bool within(const Eigen::Vector3d& q, double r) const {
    if (cells_.empty()) return false;
    const Eigen::Vector3d lo = ((q.array() - r) / cell_).floor(), hi = ((q.array() + r) / cell_).floor();
    for (double x = lo.x(); x <= hi.x(); ++x)
      for (double y = lo.y(); y <= hi.y(); ++y)
        for (double z = lo.z(); z <= hi.z(); ++z)
          for (auto [it, end] = cells_.equal_range(key(Eigen::Vector3d(x, y, z))); it != end; ++it)
            if ((it->second - q).norm() <= r) return true;
    return false;
  }

 private:
  // Cell indices wrap at 2^21 per axis.
  static std::uint64_t key(const Eigen::Vector3d& cell) {
    const auto axis = [](double v) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(v)) & 0x1fffffu;
    };
    return axis(cell.x()) | axis(cell.y()) << 21 | axis(cell.z()) << 42;
  }
  double cell_;
  std::unordered_multimap<std::uint64_t, Eigen::Vector3d> cells_;
};
}  // namespace

struct CsfaPlanner::State {
  CsfaOptions options;
  std::unique_ptr<VisitedMemory> memory;
  internal::OpenList open;  // a stack, with the bottom used by the scanline orders' extensions
  ScanResult result;
  std::size_t budget = 0;
  std::vector<RowFrame> rows;  // per point, scanline and shortest only
  struct RowStart {
    Eigen::Vector3d point;   // the row's first point
    std::size_t points = 0;  // points on the row so far
  };
  std::vector<RowStart> rowStarts;                 // per row, scanline and shortest only
  Eigen::Vector3d last = Eigen::Vector3d::Zero();  // target of the last probe (shortest)
  bool haveLast = false;
  std::unique_ptr<internal::CreaseRetries> retries;  // when options.retry.enabled
  std::vector<Hypothesis> pushed;                    // by the last report() (lastPushed)
  NoDataTargets noData;                              // shortest only
  bool saddleRows = false;                           // the saddle rows apply (CsfaOptions::saddleRows)
  bool flatterRows = false;                          // CsfaOptions::flatterRows applies
  bool parallelRows = false;                         // CsfaOptions::parallelRows applies
  bool staggerRows = false;                          // CsfaOptions::staggerRows applies
  std::optional<Eigen::Vector3d> rowReference;       // parallel rows: the first (or turned) row's travel
  bool rowsDecided = false;                          // flatter rows: the rows' direction is decided
  bool armRows = false;                              // CsfaOptions::armRows applies
  bool armChecked = false;                           // arm rows: the first row change has been seen
  double moveSeconds = std::numeric_limits<double>::quiet_NaN();  // noteMove(), for this report()
  double alongSeconds = 0.0;  // arm rows: the first row's steps' motion time
  std::size_t alongMoves = 0;
  std::vector<Eigen::Vector3d> sections;  // saddle rows' plane normals (RowFrame::section)
  double residualSquares = 0.0;           // saddle test: the curvature residuals so far
  std::size_t residuals = 0;
  double residualMeanSquare() const { return residualSquares / double(residuals); }
  std::size_t sectionPoints = 0;  // ScanResult::sectionRowPoints
  double cosSharp = 0.0;          // cos(options.retry.sharpDeg): a reading turned further is a sharp turn

  void drop(const Eigen::Vector3d& p) {
    ++result.aliased;
    if (options.recordDropped) result.dropped.push_back(p);
  }
  void nearestToTop(bool nearTop);
  void measureRows(RowFrame& ref, bool rowChange, double curvature);
  bool turnRowsIfFlatterAcross(RowFrame& ref);
  bool armCheaperAcross();
  void turnRows(RowFrame& ref);
  void pushNeighbours(const Hypothesis& h, const Eigen::Vector3d& p, const Eigen::Vector3d& n);
  void retryAfterNoData(const Hypothesis& h, const std::optional<internal::RetryTag>& tag);
  void noteRetry(const internal::RetryTag& tag);
};

// A probe that returned no data: the next free rung of its ladder (planner/csfa.h, "Crease retries").
void CsfaPlanner::State::retryAfterNoData(const Hypothesis& h, const std::optional<internal::RetryTag>& tag) {
  if (!retries || h.parent < 0 || (tag && tag->along)) return;  // a fine step starts no ladder
  const Eigen::Vector3d& p = result.points[h.parent];
  const Eigen::Vector3d& n = result.normals[h.parent];
  Eigen::Vector3d t = tag ? tag->dir : Eigen::Vector3d(h.point - p);
  if (!tag) {
    t -= t.dot(n) * n;
    if (!(t.norm() > 0.0)) return;
    t.normalize();
  }
  retries->queue(h.parent, p, n, t, tag ? tag->rung + 1 : 1);
}

// Records the probe just taken as rung `tag.rung` of a ladder.
void CsfaPlanner::State::noteRetry(const internal::RetryTag& tag) {
  const bool shorter = tag.rung <= static_cast<int>(options.retry.halvings);
  const RetryKind kind = tag.along ? RetryKind::Along : shorter ? RetryKind::Shorter : RetryKind::Tilted;
  result.retries.push_back({result.probeCount() - 1, kind, tag.rung});
}

// Shortest order: finds the free open hypothesis nearest to the last probe (dropping the taken ones met
// on the way, keeping the others' order), then moves the best one near it to the top of the stack.
// The open list finds it through a grid of cells 4 d wide over the open entries
// (planner/internal/open_list.h), with the answer of a scan over the whole list.
void CsfaPlanner::State::nearestToTop(bool nearTop) {
  const bool consuming = options.rule == AliasRule::Consuming;
  const auto taken = [&](const Eigen::Vector3d& q) { return consuming && memory->occupied(q); };
  if (!nearTop)
    for (const Hypothesis& h : open.moveNearestFreeToTop(last, 4.0 * options.step, taken)) drop(h.point);
  if (open.empty()) return;
  // Of the free open hypotheses no more than d/4 farther than the nearest, the one with the fewest free
  // neighbours (of the four pushed in its tangent plane: inside the reach and not yet occupied) goes
  // first: the frontier of what is left is followed, so no single points or short rows stay behind to
  // be fetched later by long moves.
  const double d = options.step;
  const auto freeNeighbours = [&](const Hypothesis& h) {
    const TangentFrame f = tangentFrame(h.normal);
    int free = 0;
    for (const Eigen::Vector3d& dir : {f.x, Eigen::Vector3d(-f.x), f.y, Eigen::Vector3d(-f.y)}) {
      const Eigen::Vector3d q = h.point + d * dir;
      if (options.workspace.contains(q) && !memory->occupied(q) && !noData.within(q, kOneStepPerStep * d))
        ++free;
    }
    return double(free);
  };
  if (!nearTop) {
    open.moveBestNearToTop(last, (open.back().point - last).norm(), kNearSlackPerStep * d, taken,
                           freeNeighbours);
    return;
  }
  // The top is one step on: it stays first unless a free hypothesis as near has fewer free neighbours
  // (a row's last point, a hypothesis beyond the rim); that one would otherwise be left behind and
  // fetched later by a long move. Ties keep the stack's order, so rows run on as the stack has them.
  const Eigen::Vector3d top = open.back().point;
  if (taken(top)) return;  // next() drops it and looks again
  const double topScore = freeNeighbours(open.back());
  const bool saddleRow = !rows.empty() && rows.back().section != kNoSection;
  const Eigen::Vector3d across = saddleRow ? rows.back().c : Eigen::Vector3d::Zero();
  const auto fewerThanTop = [&](const Hypothesis& h) {
    if (saddleRow && h.point != top && (h.point - last).dot(across) > kAheadPerStep * d)
      return kKeepTop + 1.0;
    const double v = freeNeighbours(h);
    if (v < topScore) return v;
    return h.point == top ? kKeepTop : kKeepTop + 1.0;
  };
  open.moveBestNearToTop(last, (top - last).norm(), kNearSlackPerStep * d, taken, fewerThanTop);
}

// Saddle and flatter rows (above): folds the step's curvature into the frame the new point inherits
// (and into the noise estimate), and with the saddle rows starts or ends its plane section.
void CsfaPlanner::State::measureRows(RowFrame& ref, bool rowChange, double curvature) {
  if (!std::isfinite(curvature)) return;
  float& smoothed = rowChange ? ref.kAcross : ref.kAlong;
  if (std::isnan(smoothed)) {
    smoothed = static_cast<float>(curvature);
  } else {
    const double residual = curvature - smoothed;
    residualSquares += residual * residual;
    ++residuals;
    smoothed = static_cast<float>((1.0 - kCurvatureSmoothing) * smoothed + kCurvatureSmoothing * curvature);
  }
  if (!saddleRows) return;  // ref.section stays kNoSection, as every frame's does
  // The smoothed value's noise is sqrt(a / 2) of a residual's (a the smoothing weight; a residual is
  // the new step's noise and the smoothed value's together).
  const double noise = residuals >= kNoiseSamples
                           ? std::sqrt(0.5 * kCurvatureSmoothing * residualMeanSquare())
                           : std::numeric_limits<double>::infinity();
  const double least = std::max(kSaddleCurvature, 3.0 * noise);
  const bool saddle = double(ref.kAlong) * double(ref.kAcross) < 0.0 && std::abs(ref.kAlong) > least &&
                      std::abs(ref.kAcross) > least;
  if (!saddle) {
    ref.section = kNoSection;
  } else if (ref.section == kNoSection) {
    ref.section = static_cast<std::int32_t>(sections.size());
    sections.push_back(ref.c);
  }
}

// Flatter rows (above): at the first row change with the noise known, whether the surface bends less
// across the rows than along them; if so every row frame so far turns a quarter turn, so that the rows
// from here on run along the step just taken. `ref` is the new point's inherited frame (its t the old
// row's travel reversed, its c along the step).
bool CsfaPlanner::State::turnRowsIfFlatterAcross(RowFrame& ref) {
  if (residuals < kNoiseSamples || std::isnan(ref.kAlong) || std::isnan(ref.kAcross)) return false;
  rowsDecided = true;
  // The across curvature is one step's: its noise is sqrt(1 - a / 2) of a residual's.
  const double step = std::sqrt((1.0 - 0.5 * kCurvatureSmoothing) * residualMeanSquare());
  const double least = std::max(kSaddleCurvature, 3.0 * step);
  if (!sections.empty() || !(std::abs(ref.kAlong) - std::abs(ref.kAcross) > least)) return false;
  turnRows(ref);
  return true;
}

// Arm rows (above): whether the step across, just taken at the first row change, cost the arm less
// than kArmCheaper of the first row's mean step; asked once.
bool CsfaPlanner::State::armCheaperAcross() {
  if (armChecked) return false;
  armChecked = true;
  return alongMoves >= kArmMoves && std::isfinite(moveSeconds) && sections.empty() &&
         moveSeconds < kArmCheaper * alongSeconds / double(alongMoves);
}

// Every row frame so far turns a quarter turn (flatter or arm rows).
void CsfaPlanner::State::turnRows(RowFrame& ref) {
  // The old rows' points each start a row of their own across them; the rows to come lie back along
  // the old rows' travel.
  for (std::size_t i = 0; i < rows.size(); ++i) {
    RowFrame& r = rows[i];
    const Eigen::Vector3d t = r.t;
    r.t = r.c;
    r.c = -t;
    std::swap(r.kAlong, r.kAcross);
    r.row = static_cast<std::uint32_t>(rowStarts.size());
    rowStarts.push_back({result.points[i], 1});
  }
  const Eigen::Vector3d t = ref.t;
  ref.t = ref.c;
  ref.c = t;
  std::swap(ref.kAlong, ref.kAcross);
  result.rowsTurned = true;
}

// Lines 17-23. Lifo pushes the paper's UP, DOWN, LEFT, RIGHT = -x, +x, -y, +y. The scanline orders push
// -c, +c, -t, +t so that the row goes on first, then the next row, then (at the end) the rows behind;
// after a row change the step back along the new row (beyond the previous row's end) goes first, so a
// row that reaches further than the previous one is not left behind.
void CsfaPlanner::State::pushNeighbours(const Hypothesis& h, const Eigen::Vector3d& p,
                                        const Eigen::Vector3d& n) {
  const auto parent = static_cast<std::int64_t>(result.points.size()) - 1;
  const TangentFrame f = tangentFrame(n);
  open.knownFrame(parent, f.x, f.y);
  Eigen::Vector3d directions[4] = {-f.x, f.x, -f.y, f.y};
  bool extension = false;
  Eigen::Vector3d along = Eigen::Vector3d::Zero();  // the row's travel (scanline and shortest)
  if (options.order != ProbeOrder::Lifo) {
    bool rowChange = false;
    RowFrame ref{f.x, n.cross(f.x)};
    if (options.order == ProbeOrder::Shortest) ref = firstRow(n, f, options.rowsAcross);
    const Eigen::Vector3d move =
        h.parent >= 0 ? Eigen::Vector3d(h.point - result.points[h.parent]) : Eigen::Vector3d::Zero();
    if (h.parent >= 0) ref = inherit(rows[h.parent], move, rowChange);
    if ((saddleRows || flatterRows) && h.parent >= 0)
      measureRows(ref, rowChange, result.stepCurvature.back());
    if (armRows && !armChecked && h.parent >= 0 && !rowChange && std::isfinite(moveSeconds)) {
      alongSeconds += moveSeconds;
      ++alongMoves;
    }
    bool turned = false;  // the rows turned onto the flatter (or the arm's cheaper) direction here
    if (armRows && rowChange && !rowsDecided && armCheaperAcross()) {
      turnRows(ref);
      turned = rowsDecided = true;
    }
    if (!turned && flatterRows && rowChange && !rowsDecided) turned = turnRowsIfFlatterAcross(ref);
    if (turned) rowChange = false;  // the step was across the old rows: along the new ones
    const Eigen::Vector3d* section =
        ref.section == kNoSection ? nullptr : &sections[static_cast<std::size_t>(ref.section)];
    if (section && !(std::abs(section->dot(n)) < kSectionMaxNormal)) section = nullptr;
    RowFrame r = rowFrame(n, f, ref, options.prefer, section);
    // Parallel rows (above): the reference is none until the first row's frame, and none again at the
    // turn until the turned row's. A saddle's plane section goes first.
    if (turned) rowReference.reset();
    if (rowReference && !section && std::abs(rowReference->dot(n)) < kSectionMaxNormal) {
      const RowFrame parallel = rowFrame(n, f, ref, rowReference, nullptr);
      if (!(std::abs(parallel.t.dot(r.t)) >= kParallelSnap)) r = parallel;
    }
    if (parallelRows && !rowReference) {
      const Eigen::Vector3d level(r.t.x(), r.t.y(), 0.0);  // with a robot (rowsAcross): made level
      rowReference = options.rowsAcross && level.norm() > 1e-6 ? Eigen::Vector3d(level.normalized()) : r.t;
    }
    if (section) ++sectionPoints;
    if (h.parent < 0 || rowChange || turned) {
      r.row = static_cast<std::uint32_t>(rowStarts.size());
      rowStarts.push_back({p, 0});
    } else {
      r.row = rows[h.parent].row;
    }
    ++rowStarts[r.row].points;
    rows.push_back(r);
    // Shortest: after a row change the step back goes first, as it may lie beyond the previous row's
    // end. When the previous row instead came round to its own start (a closed row: a ring round a
    // sphere, a pipe, a torus), the new row runs back at once, so rings alternate their direction as a
    // raster's rows do and an arm following them does not wind a joint one turn further per ring; the
    // step back is probed when the ring comes round to it.
    const bool runBackFirst = rowChange && options.order == ProbeOrder::Shortest && [&] {
      const RowStart& previous = rowStarts[rows[h.parent].row];
      const Eigen::Vector3d next = p - options.step * r.t - move;  // the previous row's next step
      return previous.points >= kClosedRowPoints &&
             (next - previous.point).norm() <= kOneStepPerStep * options.step;
    }();
    directions[0] = -r.c;
    directions[1] = r.c;
    along = r.t;
    directions[2] = rowChange && !runBackFirst ? r.t : Eigen::Vector3d(-r.t);
    directions[3] = rowChange && !runBackFirst ? Eigen::Vector3d(-r.t) : r.t;
    extension = r.extension;
  }
  const double d = options.step;
  Eigen::Vector3d targets[4];
  for (int k = 0; k < 4; ++k) targets[k] = p + d * directions[k];
  if (staggerRows)  // the rows across: kStaggerAcross d away, half a step along (see kStaggerAcross)
    for (int k = 0; k < 2; ++k) targets[k] = p + kStaggerAcross * d * directions[k] + 0.5 * d * along;
  bool occupied[4];
  memory->occupiedMany(targets, occupied);  // nothing is inserted between the four look-ups
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d& q = targets[k];
    if (!options.workspace.contains(q)) {
      ++result.outsideWorkspace;
      continue;
    }
    if (occupied[k]) {
      drop(q);
      continue;
    }
    // An extension's rows across go to the bottom, so that the row it extends goes on after it; the
    // neighbouring rows' travel usually reaches them first.
    if (extension && k < 2)
      open.push_front({q, n, parent});
    else
      open.push_back({q, n, parent});
    pushed.push_back({q, n, parent});
    ++result.hypotheses;
  }
}

CsfaPlanner::CsfaPlanner(const CsfaOptions& options) : state_(std::make_unique<State>()) {
  validate(options);
  State& s = *state_;
  s.options = options;
  s.noData = NoDataTargets(kOneStepPerStep * options.step);
  s.cosSharp = std::cos(options.retry.sharpDeg * kDegree);
  const double consumed =
      options.memory == MemoryBackend::Proximity ? options.exclusionRadius : options.leafWidth;
  s.saddleRows = options.saddleRows && options.order == ProbeOrder::Shortest && !options.prefer &&
                 consumed >= (kLatticeCellPerStep - 1e-9) * options.step;
  s.flatterRows = options.flatterRows && options.order == ProbeOrder::Shortest && !options.prefer;
  s.parallelRows = options.parallelRows;  // validate(): shortest, no prefer, a cell of the lattice
  s.staggerRows = options.staggerRows;    // validate(): shortest, a cell of the lattice
  s.armRows = options.armRows;            // validate(): shortest, no prefer
  s.open.deriveFrom(s.result.points, s.result.normals, options.step);
  const bool balls = options.memory == MemoryBackend::Proximity;
  const double cell = balls ? options.exclusionRadius : options.leafWidth;
  MemoryOptions memory{options.leafWidth, memoryBox(options.workspace, cell), options.memory};
  memory.radius = options.exclusionRadius;
  s.memory = makeVisitedMemory(memory);
  s.budget = options.probeBudget;
  if (options.retry.enabled)
    s.retries = std::make_unique<internal::CreaseRetries>(options.retry, options.step, options.workspace);
  if (options.rule == AliasRule::Literal && s.budget == 0) s.budget = kLiteralDefaultBudget;
  const double leaves = (options.workspace.extent() / cell).array().ceil().prod();
  std::size_t reserve =
      leaves < double(kReservedProbes) ? static_cast<std::size_t>(leaves) + 1 : kReservedProbes;
  if (s.budget != 0) reserve = std::min(reserve, s.budget + 1);
  s.result.probeList.reserveAddressSpace(reserve);
  internal::reserveAddressSpace(s.result.points, reserve);
  internal::reserveAddressSpace(s.result.normals, reserve);
  internal::reserveAddressSpace(s.result.stepCurvature, reserve);
}

CsfaPlanner::CsfaPlanner(const CsfaOptions& options, const Hypothesis& start) : CsfaPlanner(options) {
  begin(start);
}

void CsfaPlanner::begin(const Hypothesis& first) {
  State& s = *state_;
  if (!s.options.workspace.contains(first.point))
    throw ParameterError("start", "the start point lies outside the workspace box (reach)");
  s.open.push_back(first);
  s.result.hypotheses = 1;
}

CsfaPlanner::~CsfaPlanner() = default;
CsfaPlanner::CsfaPlanner(CsfaPlanner&&) noexcept = default;
CsfaPlanner& CsfaPlanner::operator=(CsfaPlanner&&) noexcept = default;

std::optional<Hypothesis> CsfaPlanner::next() {
  State& s = *state_;
  if (s.retries && !s.retries->empty()) {
    if (s.budget != 0 && s.result.probeCount() >= s.budget) {
      s.result.budgetExhausted = true;
      return std::nullopt;
    }
    return s.retries->pop();  // a retry is fresh by construction: no leaf test
  }
  while (!s.open.empty()) {
    if (s.budget != 0 && s.result.probeCount() >= s.budget) {
      s.result.budgetExhausted = true;
      return std::nullopt;
    }
    if (s.options.order == ProbeOrder::Shortest && s.haveLast)
      s.nearestToTop((s.open.back().point - s.last).norm() <=
                     (s.staggerRows ? kStaggerStepPerStep : kOneStepPerStep) * s.options.step);
    if (s.open.empty()) break;
    Hypothesis h = s.open.back();  // Algorithm 2, line 8: the open list is a stack
    s.open.pop_back();
    if (s.options.rule == AliasRule::Consuming && s.memory->occupied(h.point)) {
      s.drop(h.point);
      continue;
    }
    return h;
  }
  return std::nullopt;
}

void CsfaPlanner::putBack(const std::vector<Hypothesis>& aside) {
  State& s = *state_;
  for (auto it = aside.rbegin(); it != aside.rend(); ++it) {
    if (s.retries && s.retries->isRetry(*it))
      s.retries->putBack(*it);
    else
      s.open.push_back(*it);
  }
}

void CsfaPlanner::noteMove(double seconds) { state_->moveSeconds = seconds; }

void CsfaPlanner::report(const Hypothesis& h, const SensorPose& pose,
                         const std::optional<Measurement>& reading) {
  State& s = *state_;
  struct Forget {  // noteMove() holds for this report only
    double& seconds;
    ~Forget() { seconds = std::numeric_limits<double>::quiet_NaN(); }
  } forget{s.moveSeconds};
  s.pushed.clear();
  const std::optional<internal::RetryTag> tag = s.retries ? s.retries->take(h) : std::nullopt;
  const bool consuming = s.options.rule == AliasRule::Consuming;
  // A retry's target lies in its parent's leaf or ball, or is tilted away from it: it consumed a ball
  // of its own when it was queued.
  if (consuming && !tag) s.memory->occupy(h.point);
  if (!tag) ++s.result.primaryProbes;
  s.last = h.point;
  s.haveLast = true;

  // A reading whose point falls outside the reach is treated like no data: the robot cannot go there.
  const bool surface = reading && s.options.workspace.contains(reading->point);
  ProbeRecord record{h.point, pose, surface ? ProbeOutcome::Surface : ProbeOutcome::Boundary,
                     surface ? reading->point : Eigen::Vector3d::Zero()};
  s.result.addProbe(record, h.parent);
  if (tag) s.noteRetry(*tag);
  if (!surface) {
    ++s.result.boundaryProbes;
    if (s.options.order == ProbeOrder::Shortest) s.noData.add(h.point);
    s.retryAfterNoData(h, tag);
    return;
  }

  const Eigen::Vector3d& p = reading->point;
  const Eigen::Vector3d& n = reading->normal;
  s.memory->occupy(p);  // Algorithm 2, line 16
  if (s.retries) s.retries->measured(p);
  const bool sharp = h.parent >= 0 && n.dot(s.result.normals[h.parent]) < s.cosSharp;
  if (sharp) ++s.result.sharpTurns;
  s.result.points.push_back(p);
  s.result.normals.push_back(n);
  s.result.stepCurvature.push_back(
      h.parent >= 0 ? chordNormalCurvature(s.result.points[h.parent], s.result.normals[h.parent], p, n)
                    : std::numeric_limits<double>::quiet_NaN());

  s.pushNeighbours(h, p, n);
  // A shorter rung read its point: the crease still lies ahead along the ladder's direction, and the
  // new point's own step that way may never be probed (it falls in the failed step's leaf or ball). The
  // same ladder goes on from the new point with its next rung: the next halving, then the tilts.
  if (tag && !tag->along && tag->rung <= static_cast<int>(s.options.retry.halvings)) {
    Eigen::Vector3d t = tag->dir - tag->dir.dot(n) * n;
    if (t.norm() > 0.0)
      s.retries->queue(static_cast<std::int64_t>(s.result.points.size()) - 1, p, n, t.normalized(),
                       tag->rung + 1);
  }
  if (s.retries) s.retries->read(h, tag, s.result.points, s.result.normals);
}

std::size_t CsfaPlanner::openTargets() const {
  return state_->open.size() + (state_->retries ? state_->retries->size() : 0);
}
std::span<const Hypothesis> CsfaPlanner::lastPushed() const { return state_->pushed; }
const ScanResult& CsfaPlanner::result() const { return state_->result; }
void CsfaPlanner::streamProbes(const ProbeStreamOptions& o) { state_->result.probeList.stream(o); }

ScanResult CsfaPlanner::takeResult() {
  State& s = *state_;
  s.result.occupiedLeaves = s.memory->occupiedLeaves() + (s.retries ? s.retries->poseBalls() : 0);
  s.result.sectionRowPoints = s.sectionPoints;
  s.result.memoryBytes = s.memory->bytes();
  if (!s.open.empty() && s.budget != 0 && s.result.probeCount() >= s.budget) s.result.budgetExhausted = true;
  return std::move(s.result);
}

}  // namespace csfa
