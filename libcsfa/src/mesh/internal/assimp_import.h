#pragma once
// Reading a mesh file through assimp into an unwelded triangle soup. Private to the mesh area: it keeps
// assimp's headers out of everything else and hides the importer's quirks (see assimp_import.cpp).
#include <cstddef>
#include <filesystem>
#include <string>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa::mesh_internal {

struct ImportedSoup {
  TriangleMesh mesh;  // file units, node transforms applied; NOT welded (STL gives 3 vertices per facet)
  std::size_t skippedNonTriangles = 0;  // point and line primitives, which carry no surface
};

// Imports every mesh of the file's scene, triangulating polygons. Throws MeshError("<path>: <reason>")
// when assimp rejects the file or reports an error it would otherwise only log (OFF files with wrong
// counts or out-of-range indices are "repaired" silently by assimp 5.2). Coordinates are passed through
// unchecked, NaN included.
ImportedSoup importWithAssimp(const std::filesystem::path& path);

// One line of assimp's error text: control characters and runs of white space become one space.
std::string condenseMessage(const std::string& message);

}  // namespace csfa::mesh_internal
