#pragma once
// Files of `csfa curvature`: the mesh with its per-vertex principal curvatures, for MeshLab.
#include <filesystem>

#include "csfa/curvature/principal_curvatures.h"
#include "csfa/mesh/triangle_mesh.h"

namespace csfa {

// curvature.ply (ASCII): vertices with x y z nx ny nz (mm, unit) and float k1 k2 quality (1/mm;
// quality = max(|k1|, |k2|), which every MeshLab version can colour by), then the faces. Fixed
// formatting, so the same mesh gives a byte-identical file. Throws InputError when the sizes disagree
// or the file cannot be written.
void writeCurvaturePly(const std::filesystem::path& path, const TriangleMesh& mesh,
                       const PrincipalCurvatures& c);

}  // namespace csfa
