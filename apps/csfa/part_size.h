#pragma once
// A part less than one step across is almost always a file in another unit (metres, inches): the scan
// would take one probe or none, and say only that the sensor sees no surface. Shared by the CLI
// (mesh_source.h) and the Python module.
#include <string>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa::cli {

// Throws InputError "<what>: the part is X mm across (its box's diagonal), less than one step (D mm)"
// followed by ": is it in another unit? " and `scaleHint` (how this front end converts to mm) when the
// hint is not empty.
void checkPartSize(const TriangleMesh& mesh, double step, const std::string& what,
                   const std::string& scaleHint);

}  // namespace csfa::cli
