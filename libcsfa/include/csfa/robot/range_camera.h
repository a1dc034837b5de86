#pragma once
// Environmental sensing for the avoidance (`--avoid-collisions`, robot/transit_planner.h): a coarse
// range camera, simulated like any sensor by casting rays at the scene (the mesh through the ray
// caster); the planner and the avoidance see only the points it returns, never the mesh.
//
//   * Cell views, taken once before the scan: one camera above the workspace box looking down (over
//     the safe point), and RangeCameraOptions::views - 1 more around it evenly in azimuth, alternately
//     at 45 deg above and 30 deg below the box centre (the underside of a part held up), each looking at the
//     box centre from twice the box's half-diagonal (at least the half-diagonal plus the retract height), so
//     the whole box is in view.
//   * Wrist views: with RangeCameraOptions::every = N, a camera on the flange looking along the tool
//     axis takes a view after every N-th measured probe, from the measuring pose (the arm is there
//     anyway: no motion added).
//   * Each view is a square grid of rays x rays rays over the full angle fov, range-limited; a hit
//     returns eye + (t + e) dir with e ~ N(0, noise^2) from a stream seeded by the avoidance seed, so
//     the same seed gives the same points. Surface the views do not see (occluded, out of range) is
//     still unknown, as before: the discovered points and the guesses just beyond them.
//   * Each point's normal is estimated from the view's own neighbouring hits, as a depth image's; the
//     avoidance uses the points as obstacle and, where the scan skips a target, as places to go on
//     from (robot/transit_planner.h).
//   * The points are thinned to one per cell of RangeCameraOptions::cell mm (the first in ray order
//     kept), so that a wrist view that sees the same surface again adds little.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <unordered_set>
#include <vector>

#include "csfa/geometry/aabb.h"
#include "csfa/raycast/ray_caster.h"

namespace csfa {

struct RangeCameraOptions {
  std::size_t views = 9;  // cell views before the scan: above the box, then around it; default 9;
                          // [0, 64], 0 = none
  std::size_t every = 0;  // wrist view after every N-th measured probe; default 0 = none; [0, 1e6]
  std::size_t rays = 64;  // rays per side of a view's square grid; default 64; [2, 1024]
  double fov = 90.0;      // full angle of a view, deg; default 90; (0, 170]
  double range = 3000.0;  // farthest hit returned, mm; default 3000; (0, 1e5]
  double noise = 0.5;     // range noise sigma, mm; default 0.5; [0, 20]
  double cell = 4.0;      // thinning cell, mm; default 4; (0, 100]
};
void validate(const RangeCameraOptions& options);  // throws ParameterError naming the option

// Where a view is taken from and what it looks at.
struct CameraView {
  Eigen::Vector3d eye;
  Eigen::Vector3d look;  // unit
};

// The cell views for a workspace box (RangeCameraOptions::views of them); `retract` as the safe point's.
std::vector<CameraView> cellViews(const Aabb& workspace, std::size_t views, double retract);

// A coarse range camera over a scene (simulation: the true mesh's ray caster).
class RangeCamera {
 public:
  RangeCamera(const RayCaster& scene, const RangeCameraOptions& options, std::uint64_t seed);
  // The new hit points of one view (thinned against every point this camera returned before), and in
  // `normals` (when given) each one's normal from the view itself: the cross product of the steps to
  // the neighbouring rays' hits (right or left, down or up, each within 4 ray spacings of depth),
  // turned towards the eye; the ray reversed when no neighbour hits.
  std::vector<Eigen::Vector3d> view(const CameraView& v, std::vector<Eigen::Vector3d>* normals = nullptr);
  std::size_t views() const { return views_; }

 private:
  const RayCaster& scene_;
  RangeCameraOptions o_;
  std::mt19937_64 rng_;
  bool haveSpare_ = false;
  double spare_ = 0.0;
  std::unordered_set<std::uint64_t> taken_;
  std::size_t views_ = 0;
};

}  // namespace csfa
