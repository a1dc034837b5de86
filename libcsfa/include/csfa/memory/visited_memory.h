#pragma once
// The planner's memory of visited space: a uniform grid of cubic leaves of width w over the workspace
// box (Section 2: "a 3D analogue to 2D pixels"). The leaves are PCL's octree leaves: points are rounded to
// float, and the grid is the box re-centred to a side of 2^depth leaves, so leaf (i, j, k) holds the
// float points c + w [i, i+1) x [j, j+1) x [k, k+1) with c slightly below the box minimum. Octree and
// Hash differ in speed and size, never in answers (tests/memory/visited_memory_test.cpp); the proximity
// backend is a different memory (balls, not leaves) and answers differently by design.
#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <span>
#include <string>

#include "csfa/geometry/aabb.h"

namespace csfa {

enum class MemoryBackend {
  Octree,     // PCL's OctreePointCloudOccupancy: the paper's structure
  Hash,       // hash of 8^3 bricks of PCL's octree leaves: the same answers, ~1-2 bytes per surface leaf
  Proximity,  // balls instead of leaves: a point is taken when within `radius` (the exclusion
              // radius) of a stored point; orientation-free, used by the online mode
};

// "hash" | "octree" | "proximity"; throws ParameterError
MemoryBackend parseMemoryBackend(const std::string& name);
std::string toString(MemoryBackend backend);

struct MemoryOptions {
  double leafWidth = 1.0;  // leaf width w (octree, hash), mm; default 1; > 0 and box / w < 2^20
                           // per axis
  Aabb workspace;          // box the memory covers, mm; points outside are never stored
  MemoryBackend backend = MemoryBackend::Hash;  // container; default hash; answers never depend on it
  double radius = 0.0;  // exclusion radius (proximity only), mm; > 0 and box / r < 2^20
  // Proximity only: stored points whose exact coordinates stay in memory (the comparisons read them only
  // for a distance within ~1e-5 r of r); later ones go to an unnamed file in `spillFolder`. Default
  // 2^20 (24 MB); 0 = from the first; all stay in memory when the file cannot be created.
  std::size_t exactInMemory = std::size_t{1} << 20;
  std::string spillFolder = "";  // proximity only: where that file lives; empty = the system temp folder
};

class VisitedMemory {
 public:
  virtual ~VisitedMemory() = default;
  // Whether the leaf containing `p` is occupied. Points outside the workspace are reported occupied
  // (nothing may be hypothesised there).
  virtual bool occupied(const Eigen::Vector3d& p) const = 0;
  // occupied() of every point, answers[i] for points[i] (answers.size() >= points.size()): the
  // planner's four neighbour look-ups at once. Backends may overlap their memory accesses (the hash
  // prefetches every slot before reading one); the answers are occupied()'s. Default: one call each.
  virtual void occupiedMany(std::span<const Eigen::Vector3d> points, std::span<bool> answers) const {
    for (std::size_t i = 0; i < points.size(); ++i) answers[i] = occupied(points[i]);
  }
  // Marks the leaf containing `p`; returns true if it was free. Outside the workspace: no-op, false.
  virtual bool occupy(const Eigen::Vector3d& p) = 0;
  virtual std::size_t occupiedLeaves() const = 0;
  virtual std::size_t bytes() const = 0;  // approximate heap footprint
  const MemoryOptions& options() const { return options_; }
  bool inWorkspace(const Eigen::Vector3d& p) const { return options_.workspace.contains(p); }

 protected:
  explicit VisitedMemory(const MemoryOptions& options) : options_(options) {}
  MemoryOptions options_;
};

// Throws ParameterError for a non-positive leaf or radius, an empty box or too many leaves per axis.
std::unique_ptr<VisitedMemory> makeVisitedMemory(const MemoryOptions& options);

}  // namespace csfa
