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
#include <span>
#include <vector>

#include "csfa/planner/csfa.h"

namespace csfa::internal {

// Which ladder a pending retry belongs to and where on it, or which walk along a crease line.
struct RetryTag {
  std::int64_t parent = -1;                        // index of the parent point in ScanResult::points
  Eigen::Vector3d dir = Eigen::Vector3d::UnitX();  // unit tangent direction of the failed step (a fine
                                                   // step's: of the walk along the line)
  int rung = 1;                                    // 1..K; for a fine step, its position on the walk
  bool along = false;                              // a fine step along a crease line
  Eigen::Vector3d faces[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  // a fine step's: the normals of the two faces
  Eigen::Vector3d line = Eigen::Vector3d::Zero();  // a fine step's: a point of the crease line (dir)
  Eigen::Vector3d sides[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  // a fine step's: per face, the unit direction in
  // it from the line towards the face's reading
  int face = -1;  // a fine step's: -1 on a walk straddling the line; 0 or 1 on a walk along the
                  // edge of faces[face] (faceEdgePose)
};

// The first pose of a walk along the edge of one face at a crease line through `onLine` with unit
// direction `along`, for a beam circle of radius a = o.aperture: square on to the face (normal `n`),
// its target on the face's plane (a/2 + margin) mm from the line along `side` (unit, in the face, away
// from the line), and the beam triangle turned (Hypothesis::roll) so that two beams lie on a line
// parallel to the crease, `margin` mm from it on the face, and the third across, a/2 + a farther away.
// At a convex crease of more than 90 degrees, where no pose straddling the line reads within the
// sensor's window, this reads the face's nearest point a tri-laser can: (a/2 + margin) from the line,
// against a to a/2 with the triangle turned as the axis's frame turns it.
Hypothesis faceEdgePose(const CreaseRetryOptions& o, const Eigen::Vector3d& onLine, const Eigen::Vector3d& n,
                        const Eigen::Vector3d& side, double margin);

// The first pose of a walk along the crease line where the tangent planes of (p, np) and (q, nq)
// meet, when the normals differ by 20-155 degrees and the line lies within 2 (a + d) of both points:
// along the bisector of the two normals, its target the line's point nearest the chord's midpoint
// (`onLine`) moved by (a/2) tan(turn/2) into the part at a convex crease and out of it at a concave
// one. `along` receives the line's unit direction np x nq.
std::optional<Hypothesis> creaseLinePose(const CreaseRetryOptions& o, double d, const Eigen::Vector3d& p,
                                         const Eigen::Vector3d& np, const Eigen::Vector3d& q,
                                         const Eigen::Vector3d& nq, Eigen::Vector3d& along,
                                         Eigen::Vector3d& onLine);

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
  void measured(const Eigen::Vector3d& p);  // a point any probe measured
  // The probe of `h` (a retry or fine step when `tag` is set) read the last of `points` (with the last
  // of `normals`); called for every reading. Starts a walk along a crease line the fill has just
  // crossed, or takes the walk `h` is on one step further (planner/csfa.h, "Fine steps along the
  // crease line").
  void read(const Hypothesis& h, const std::optional<RetryTag>& tag, std::span<const Eigen::Vector3d> points,
            std::span<const Eigen::Vector3d> normals);
  std::size_t poseBalls() const;  // retries and fine steps queued so far
 private:
  // Queues the fine step `h` (in front: a walk runs to its end); false when its pose's ball is taken.
  bool queueAlong(const Hypothesis& h, const RetryTag& tag);
  // The first poses of the two face-edge walks along the line of `tag` (a sharp convex crease), each
  // unless a walk has read a point near its target already.
  void startFaceWalks(const RetryTag& tag);
  // Queues the first pose of a walk along the crease line between the faces of readings `a` (an
  // ancestor) and `index`, if their tangent planes meet near both.
  void startWalk(std::int64_t a, std::int64_t index, std::span<const Eigen::Vector3d> points,
                 std::span<const Eigen::Vector3d> normals);
  // Starts the walks of the crossings kept while a face had too few votes, now that both faces have.
  void startDeferredWalks(std::span<const Eigen::Vector3d> points, std::span<const Eigen::Vector3d> normals);
  bool isFace(const Eigen::Vector3d& n) const;  // n's bin holds a face's votes
  using Key = std::array<double, 3>;
  static Key key(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }
  CreaseRetryOptions options_;
  double step_;
  std::deque<Hypothesis> pending_;
  std::map<Key, RetryTag> tags_;  // by target, for the retries queued or taken and not yet reported
  std::unique_ptr<VisitedMemory> points_, poses_;
  std::vector<std::int64_t> parentOf_;  // per point read: the point its hypothesis came from, or -1
  std::vector<bool> fine_;              // per point read: by a fine step
  static std::array<int, 3> normalBin(const Eigen::Vector3d& n);
  std::map<std::array<int, 3>, int> votes_;  // readings (not fine steps) per normal bin
  struct Crossing {
    std::int64_t at, from;  // a reading and its ancestor turned by kMinTurnDeg or more
  };
  std::vector<Crossing> deferred_;              // crossings whose faces had too few votes when read
  std::unique_ptr<VisitedMemory> along_;        // the fine steps' pose balls (radius s/2); null when N = 0
  std::unique_ptr<VisitedMemory> alongPoints_;  // the points fine steps read (radius 0.6 s)
  std::unique_ptr<VisitedMemory> walked_;       // their feet on the walks' lines (radius s)
};

}  // namespace csfa::internal
