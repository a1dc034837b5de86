#pragma once
// Files a scan writes. All text formats use fixed "%.6f"-style formatting so that the same scan gives
// byte-identical files. PLY files are ASCII and open in MeshLab.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "csfa/planner/csfa.h"

namespace csfa {

// points.ply: vertices with x y z nx ny nz, in the given order.
void writePointCloudPly(const std::filesystem::path& path, const std::vector<Eigen::Vector3d>& points,
                        const std::vector<Eigen::Vector3d>& normals);
// Reads x y z (and nx ny nz when present) from an ASCII or binary PLY point cloud or mesh vertex list.
// Throws InputError naming the file on anything malformed.
std::vector<Eigen::Vector3d> readPointCloud(const std::filesystem::path& path);

// path.csv: index,target_x,target_y,target_z,result,measured_x,measured_y,measured_z (one row per probe;
// result is surface|boundary; measured columns empty for boundary probes).
void writePathCsv(const std::filesystem::path& path, const ScanResult& scan);
// path.ply: the sensor targets as vertices joined by edges in probe order (MeshLab shows the polyline).
void writePathPly(const std::filesystem::path& path, const ScanResult& scan);

// Writes text to `path` (whole file at once).
void writeText(const std::filesystem::path& path, const std::string& text);

// An output folder written all-or-nothing: files go to a hidden staging folder beside `final` and are
// moved into it on commit(); if the object dies uncommitted, the staging folder is removed and `final`
// is untouched. `final` may be new, empty, or an earlier csfa output folder: then the files the earlier
// run wrote (listed in its .csfa-files) are replaced and anything else in the folder is left alone.
class StagedFolder {
 public:
  explicit StagedFolder(std::filesystem::path final);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  std::filesystem::path file(const std::string& name) const { return staging_ / name; }
  void commit();

 private:
  std::filesystem::path final_, staging_;
  bool committed_ = false;
};

}  // namespace csfa
