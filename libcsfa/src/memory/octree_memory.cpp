// PCL octree backend: the paper's memory ("Simon Perrault's Octree", here PCL's occupancy octree).
#include "memory/internal/octree_memory.h"

#include <pcl/octree/octree_pointcloud_occupancy.h>
#include <pcl/point_types.h>

namespace csfa::internal {

namespace {

class OctreeMemory final : public VisitedMemory {
 public:
  explicit OctreeMemory(const MemoryOptions& options) : VisitedMemory(options), octree_(options.leafWidth) {
    const Aabb& b = options.workspace;
    octree_.defineBoundingBox(b.min.x(), b.min.y(), b.min.z(), b.max.x(), b.max.y(), b.max.z());
  }
  bool occupied(const Eigen::Vector3d& p) const override {
    if (!inWorkspace(p)) return true;
    return octree_.isVoxelOccupiedAtPoint(toPcl(p));
  }
  bool occupy(const Eigen::Vector3d& p) override {
    if (!inWorkspace(p)) return false;
    const pcl::PointXYZ q = toPcl(p);
    if (octree_.isVoxelOccupiedAtPoint(q)) return false;
    octree_.setOccupiedVoxelAtPoint(q);
    ++leaves_;
    return true;
  }
  std::size_t occupiedLeaves() const override { return leaves_; }
  std::size_t bytes() const override {
    // Leaf and branch nodes as PCL allocates them; branches approximated as one per 8 leaves per level.
    using Leaf = pcl::octree::OctreeLeafNode<pcl::octree::OctreeContainerEmpty>;
    using Branch = pcl::octree::OctreeBranchNode<pcl::octree::OctreeContainerEmpty>;
    return leaves_ * sizeof(Leaf) + (leaves_ / 7 + 1) * sizeof(Branch);
  }

 private:
  // PCL stores points as float; its keys are floor((p - min) / w) on those floats.
  static pcl::PointXYZ toPcl(const Eigen::Vector3d& p) {
    return pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  mutable pcl::octree::OctreePointCloudOccupancy<pcl::PointXYZ> octree_;
  std::size_t leaves_ = 0;
};

}  // namespace

std::unique_ptr<VisitedMemory> makeOctreeMemory(const MemoryOptions& options) {
  return std::make_unique<OctreeMemory>(options);
}

}  // namespace csfa::internal
