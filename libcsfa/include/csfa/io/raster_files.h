#pragma once
// Files of `csfa raster`: the raster path for the NDT pass (planner/raster_path.h). Fixed "%.6f"
// numbers, so the same input gives byte-identical files.
#include <filesystem>

#include "csfa/planner/raster_path.h"

namespace csfa {

// raster.csv: x,y,z,nx,ny,nz, one row per waypoint in driving order (mm; unit normals).
void writeRasterCsv(const std::filesystem::path& path, const RasterPath& raster);
// raster.ply: the waypoints (x y z nx ny nz, colour: yellow, red where a segment starts after a jump
// longer than 2 d) joined by edges in driving order (MeshLab shows the polyline).
void writeRasterPly(const std::filesystem::path& path, const RasterPath& raster, double spacing);

}  // namespace csfa
