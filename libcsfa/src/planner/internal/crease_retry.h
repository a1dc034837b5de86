#pragma once
// The crease retries of the CSFA planner (planner/csfa.h, "Crease retries"): the ladder of retries of a
// failed step and the bookkeeping that keeps them bounded. Private to the planner.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>

#include "csfa/planner/csfa.h"

namespace csfa::internal {

// Which ladder a pending retry belongs to and where on it.
struct RetryTag {
  std::int64_t parent = -1;                        // index of the parent point in ScanResult::points
  Eigen::Vector3d dir = Eigen::Vector3d::UnitX();  // unit tangent direction of the failed step
  int rung = 1;                                    // 1..K
};

// Rung `rung` (1..K) of the ladder from point p with unit normal n along unit tangent t for step d:
// the retry's target and normal, and its kind. Nothing for a rung past the last.
struct Rung {
  Eigen::Vector3d point, normal;
  RetryKind kind = RetryKind::Shorter;
};
std::optional<Rung> ladderRung(const CreaseRetryOptions& o, double d, const Eigen::Vector3d& p,
                               const Eigen::Vector3d& n, const Eigen::Vector3d& t, int rung);

// The retries of one scan: the queue of pending retries (served before the open list), the points
// measured and the poses retried (balls of radius r_f, proximity memories).
class CreaseRetries {
 public:
  CreaseRetries(const CreaseRetryOptions& options, double step, const Aabb& workspace);
  ~CreaseRetries();

  // Queues the first free rung from `rung` on of the ladder from point `parent` (p, n) along t;
  // false when none is left.
  bool queue(std::int64_t parent, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
             const Eigen::Vector3d& t, int rung);
  bool empty() const { return pending_.empty(); }
  std::size_t size() const { return pending_.size(); }
  Hypothesis pop();                                   // the next pending retry
  void putBack(const Hypothesis& h);                  // a retry taken but not probed goes back in front
  std::optional<RetryTag> take(const Hypothesis& h);  // the tag of a retry being reported, if it is one
  bool isRetry(const Hypothesis& h) const;
  void measured(const Eigen::Vector3d& p);                            // a point any probe measured
  std::size_t poseBalls() const { return poses_->occupiedLeaves(); }  // retries queued so far

 private:
  using Key = std::array<double, 3>;
  static Key key(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }
  CreaseRetryOptions options_;
  double step_;
  std::deque<Hypothesis> pending_;
  std::map<Key, RetryTag> tags_;  // by target, for the retries queued or taken and not yet reported
  std::unique_ptr<VisitedMemory> points_, poses_;
};

}  // namespace csfa::internal
