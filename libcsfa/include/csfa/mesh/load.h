#pragma once
// Reading a researcher's mesh (STL ASCII/binary, OBJ, PLY, OFF) into a validated, welded TriangleMesh.
#include <cstddef>
#include <filesystem>
#include <string>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa {

struct LoadOptions {
  double scale = 1.0;  // factor from file units to mm (STL has no units); default 1; must be finite, > 0
};

struct LoadResult {
  TriangleMesh mesh;
  std::size_t droppedDegenerateFaces = 0;  // zero-area faces removed among good ones (reported as a warning)
  std::size_t inputVertices = 0;           // vertex count before welding
};

// Loads, welds identical positions and validates. Throws MeshError naming the file and the defect for:
// missing/unreadable file, unknown format, parse failure, no faces, non-finite coordinates,
// non-manifold edges (an edge shared by more than two faces), only degenerate faces.
LoadResult loadMesh(const std::filesystem::path& path, const LoadOptions& options = {});

// The same checks on an in-memory mesh (welds, drops degenerate faces, throws MeshError with `what`
// naming the source). Used by loadMesh and by generators' tests.
LoadResult validateMesh(TriangleMesh mesh, const std::string& what);

// Writes a mesh as binary STL (used by `csfa mesh` and tests; the format every CAD tool reads).
void writeStl(const TriangleMesh& mesh, const std::filesystem::path& path);

}  // namespace csfa
