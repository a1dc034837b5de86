#include "csfa/memory/visited_memory.h"

#include <cmath>
#include <string>

#include "csfa/error.h"
#include "memory/internal/hash_memory.h"
#include "memory/internal/octree_memory.h"
#include "memory/internal/proximity_memory.h"

namespace csfa {

MemoryBackend parseMemoryBackend(const std::string& name) {
  if (name == "octree") return MemoryBackend::Octree;
  if (name == "hash") return MemoryBackend::Hash;
  if (name == "proximity") return MemoryBackend::Proximity;
  throw ParameterError("memory", "unknown backend '" + name + "' (expected hash, octree or proximity)");
}

std::string toString(MemoryBackend backend) {
  switch (backend) {
    case MemoryBackend::Octree:
      return "octree";
    case MemoryBackend::Hash:
      return "hash";
    case MemoryBackend::Proximity:
      return "proximity";
  }
  return "unknown";
}

std::unique_ptr<VisitedMemory> makeVisitedMemory(const MemoryOptions& options) {
  const bool balls = options.backend == MemoryBackend::Proximity;
  const double cell = balls ? options.radius : options.leafWidth;
  const std::string what = balls ? "exclusion radius" : "leaf width";
  if (!(cell > 0.0) || !std::isfinite(cell))
    throw ParameterError(what + " must be a positive number of mm, got " + std::to_string(cell));
  if (options.workspace.empty() || !options.workspace.min.allFinite() || !options.workspace.max.allFinite())
    throw ParameterError("workspace box is empty or not finite");
  const double cells = (options.workspace.extent() / cell).maxCoeff();
  if (cells >= double(1 << 20))
    throw ParameterError(what + " " + std::to_string(cell) + " mm is too small for a workspace " +
                         std::to_string(options.workspace.extent().maxCoeff()) +
                         " mm wide (more than 2^20 cells per axis)");
  switch (options.backend) {
    case MemoryBackend::Octree:
      return internal::makeOctreeMemory(options);
    case MemoryBackend::Hash:
      return internal::makeHashMemory(options);
    case MemoryBackend::Proximity:
      return internal::makeProximityMemory(options);
  }
  throw ParameterError("unknown memory backend");
}

}  // namespace csfa
