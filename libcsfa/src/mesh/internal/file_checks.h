#pragma once
// Checks a mesh file's structure before assimp reads it, for what assimp gets wrong: counts in a
// header that the file cannot hold (assimp allocates them first: minutes and gigabytes for a 230-byte
// file), OFF faces with negative or out-of-range indices (assimp "repairs" them silently), malformed
// OBJ vertex lines (assimp drops them and later reports "vertex index out of range"), and truncated or
// compressed STL files (assimp: "Failed to determine STL storage representation"). Private to the mesh
// area.
#include <filesystem>

namespace csfa::mesh_internal {

// Dispatches on the extension (.stl, .obj, .ply, .off, any case). Throws MeshError("<path>: <reason>").
// Reads at most the header of STL and PLY files; OFF and OBJ are scanned line by line.
void checkFileStructure(const std::filesystem::path& path);

}  // namespace csfa::mesh_internal
