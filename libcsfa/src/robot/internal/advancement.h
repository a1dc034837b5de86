#pragma once
// Conservative advancement of the arm's bodies along a joint-space move against any obstacle that can
// say how far a body is from it (robot/collision_model.h, header comment): the true mesh (FCL) and the
// discovered points (robot/transit_planner.h).
#include <algorithm>
#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include "csfa/robot/collision_model.h"

namespace csfa::internal {

class BodyDistance {
 public:
  virtual ~BodyDistance() = default;
  // The reported distance d of body `c` satisfies d_true <= d <= (1 + relErr()) d_true, mm (0 inside).
  virtual double distance(const Capsule& c) const = 0;
  // A cheap lower bound on the distance of `c` (its box to the obstacle's box), mm.
  virtual double lowerBound(const Capsule& c) const = 0;
  virtual double relErr() const = 0;
};

// Per-body clearance (obstacle and floor) of one configuration, every body queried: the reference.
double referenceClearance(const std::array<Capsule, kArmBodies>& bodies, const ArmGeometry& geometry,
                          const BodyDistance& obstacle);
// The smallest clearance of the bodies, culled by the lower bounds (the minimum is a queried one).
double culledClearance(const std::array<Capsule, kArmBodies>& bodies, const ArmGeometry& geometry,
                       const BodyDistance& obstacle);

// The move from -> to by the culled per-body advancement (or the reference one).
MoveClearance advanceMove(const Ur10e& robot, const JointVector& from, const JointVector& to,
                          const ArmGeometry& geometry, const BodyDistance& obstacle, bool reference);

// Distance between two boxes given by corners, mm (0 when they overlap).
double boxDistance(const Eigen::Vector3d& amin, const Eigen::Vector3d& amax, const Eigen::Vector3d& bmin,
                   const Eigen::Vector3d& bmax);
// The box of a body (segment grown by its radius; a flat end by its disc), mm.
void bodyBox(const Capsule& c, Eigen::Vector3d& lo, Eigen::Vector3d& hi);
// Distance from p to the body (capsule, or flat-ended cylinder), mm; 0 inside.
double pointBodyDistance(const Eigen::Vector3d& p, const Capsule& c);
// Lower bound on the distance from the body to anything in the box [lo, hi] (the body's box to it, and
// the distance from its centre less its half diagonal), mm; blo, bhi: the body's box.
double boxBound(const Capsule& c, const Eigen::Vector3d& blo, const Eigen::Vector3d& bhi,
                const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

// Nearest-first search of a box tree (nodes with left, right = -1 at a leaf, and a leaf's item range
// begin..end): the least of `best` and leaf(i) over the items, skipping a subtree whose lower bound
// bound(node) is within relErr of the best so far (so the answer is within 1 + relErr of the true
// one), and stopping once a contact (<= 0) is found; the answer is clamped to >= 0.
template <class Nodes, class Bound, class Leaf>
double nearestFirst(const Nodes& nodes, double best, double relErr, const Bound& bound, const Leaf& leaf) {
  std::vector<std::pair<int, double>> stack{{0, bound(0)}};
  while (!stack.empty() && best > 0.0) {
    const auto [n, lb] = stack.back();
    stack.pop_back();
    if (lb >= best || lb * (1.0 + relErr) >= best) continue;
    const auto& node = nodes[static_cast<std::size_t>(n)];
    if (node.left < 0) {
      for (std::size_t i = node.begin; i < node.end && best > 0.0; ++i) best = std::min(best, leaf(i));
      continue;
    }
    const double bl = bound(node.left), br = bound(node.right);
    if (bl <= br) {  // the nearer child is taken first
      stack.push_back({node.right, br});
      stack.push_back({node.left, bl});
    } else {
      stack.push_back({node.left, bl});
      stack.push_back({node.right, br});
    }
  }
  return std::max(best, 0.0);
}

}  // namespace csfa::internal
