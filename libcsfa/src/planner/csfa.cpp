#include "csfa/planner/csfa.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "csfa/error.h"
#include "csfa/planner/online_curvature.h"
#include "csfa/geometry/tangent_frame.h"
#include "memory/internal/address_space.h"

namespace csfa {

AliasRule parseAliasRule(const std::string& name) {
  if (name == "consuming") return AliasRule::Consuming;
  if (name == "literal") return AliasRule::Literal;
  throw ParameterError("alias_rule", "unknown rule '" + name + "' (expected consuming or literal)");
}

std::string toString(AliasRule rule) { return rule == AliasRule::Literal ? "literal" : "consuming"; }

namespace {
// A cell size (leaf width or exclusion radius) named `key`: positive, finite, and within a factor 100
// of the step either way.
void checkCell(const std::string& key, const std::string& what, double cell, double step) {
  if (!(cell > 0.0) || !std::isfinite(cell))
    throw ParameterError(key, what + " must be a positive number of mm, got " + formatNumber(cell));
  if (cell < 0.01 * step)
    throw ParameterError(key, what + " " + formatNumber(cell) + " mm is absurd for step " + formatNumber(step) +
                                  " mm (less than a hundredth of a step)");
  if (cell > 100.0 * step)
    throw ParameterError(key, what + " " + formatNumber(cell) + " mm is absurd for step " + formatNumber(step) +
                                  " mm (more than 100 steps)");
}
}  // namespace

void validate(const CsfaOptions& o) {
  if (!(o.step > 0.0 && o.step <= 1000.0))
    throw ParameterError("step", "must be in (0, 1000] mm, got " + formatNumber(o.step));
  if (o.memory == MemoryBackend::Proximity)
    checkCell("exclusion_radius", "the exclusion radius", o.exclusionRadius, o.step);
  else
    checkCell("leaf", "the leaf width", o.leafWidth, o.step);
  if (o.workspace.empty() || !o.workspace.min.allFinite() || !o.workspace.max.allFinite())
    throw ParameterError("reach", "the workspace box is empty or not finite");
}

namespace {
constexpr std::size_t kLiteralDefaultBudget = 20'000'000;
// Probes the result vectors reserve address space for up front (see memory/internal/address_space.h):
// 2^24 probes, about 2.5 GB of address space and no physical memory until written.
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
}

struct CsfaPlanner::State {
  CsfaOptions options;
  std::unique_ptr<VisitedMemory> memory;
  std::vector<Hypothesis> open;
  ScanResult result;
  std::size_t budget = 0;

  void drop(const Eigen::Vector3d& p) {
    ++result.aliased;
    if (options.recordDropped) result.dropped.push_back(p);
  }
};

CsfaPlanner::CsfaPlanner(const CsfaOptions& options) : state_(std::make_unique<State>()) {
  validate(options);
  State& s = *state_;
  s.options = options;
  const bool balls = options.memory == MemoryBackend::Proximity;
  const double cell = balls ? options.exclusionRadius : options.leafWidth;
  MemoryOptions memory{options.leafWidth, memoryBox(options.workspace, cell), options.memory};
  memory.radius = options.exclusionRadius;
  s.memory = makeVisitedMemory(memory);
  s.budget = options.probeBudget;
  if (options.rule == AliasRule::Literal && s.budget == 0) s.budget = kLiteralDefaultBudget;
  const double leaves = (options.workspace.extent() / cell).array().ceil().prod();
  std::size_t reserve = leaves < double(kReservedProbes) ? static_cast<std::size_t>(leaves) + 1 : kReservedProbes;
  if (s.budget != 0) reserve = std::min(reserve, s.budget + 1);
  internal::reserveAddressSpace(s.result.probes, reserve);
  internal::reserveAddressSpace(s.result.points, reserve);
  internal::reserveAddressSpace(s.result.normals, reserve);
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
  while (!s.open.empty()) {
    if (s.budget != 0 && s.result.probes.size() >= s.budget) {
      s.result.budgetExhausted = true;
      return std::nullopt;
    }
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
  std::vector<Hypothesis>& open = state_->open;
  for (auto it = aside.rbegin(); it != aside.rend(); ++it) open.push_back(*it);
}

void CsfaPlanner::report(const Hypothesis& h, const SensorPose& pose, const std::optional<Measurement>& reading) {
  State& s = *state_;
  const bool consuming = s.options.rule == AliasRule::Consuming;
  if (consuming) s.memory->occupy(h.point);

  // A reading whose point falls outside the reach is treated like no data: the robot cannot go there.
  const bool surface = reading && s.options.workspace.contains(reading->point);
  ProbeRecord record{h.point, pose, surface ? ProbeOutcome::Surface : ProbeOutcome::Boundary,
                     surface ? reading->point : Eigen::Vector3d::Zero()};
  s.result.probes.push_back(record);
  if (!surface) {
    ++s.result.boundaryProbes;
    return;
  }

  const Eigen::Vector3d& p = reading->point;
  const Eigen::Vector3d& n = reading->normal;
  s.memory->occupy(p);  // Algorithm 2, line 16
  const auto parent = static_cast<std::int64_t>(s.result.points.size());
  s.result.points.push_back(p);
  s.result.normals.push_back(n);
  s.result.stepCurvature.push_back(
      h.parent >= 0 ? chordNormalCurvature(s.result.points[h.parent], s.result.normals[h.parent], p, n)
                    : std::numeric_limits<double>::quiet_NaN());

  // Lines 17-23, in the paper's order UP, DOWN, LEFT, RIGHT = -x, +x, -y, +y.
  const TangentFrame f = tangentFrame(n);
  const double d = s.options.step;
  const Eigen::Vector3d directions[4] = {-f.x, f.x, -f.y, f.y};
  for (const Eigen::Vector3d& dir : directions) {
    const Eigen::Vector3d q = p + d * dir;
    if (!s.options.workspace.contains(q)) {
      ++s.result.outsideWorkspace;
      continue;
    }
    if (s.memory->occupied(q)) {
      s.drop(q);
      continue;
    }
    s.open.push_back({q, n, parent});
    ++s.result.hypotheses;
  }
}

std::size_t CsfaPlanner::openTargets() const { return state_->open.size(); }
const ScanResult& CsfaPlanner::result() const { return state_->result; }

ScanResult CsfaPlanner::takeResult() {
  State& s = *state_;
  s.result.occupiedLeaves = s.memory->occupiedLeaves();
  s.result.memoryBytes = s.memory->bytes();
  if (!s.open.empty() && s.budget != 0 && s.result.probes.size() >= s.budget) s.result.budgetExhausted = true;
  return std::move(s.result);
}

}  // namespace csfa
