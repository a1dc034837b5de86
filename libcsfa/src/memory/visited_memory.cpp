#include "csfa/memory/visited_memory.h"

#include <cmath>
#include <string>

#include "csfa/error.h"
#include "internal/hash_memory.h"
#include "internal/octree_memory.h"
#include "internal/proximity_memory.h"

namespace csfa {

MemoryBackend parseMemoryBackend(const std::string& name) {
  if (name == "octree") return MemoryBackend::Octree;
  if (name == "hash") return MemoryBackend::Hash;
  if (name == "proximity") return MemoryBackend::Proximity;
  throw ParameterError("--memory: unknown backend '" + name + "' (expected hash, octree or proximity)");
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
  if (!(options.leafWidth > 0.0) || !std::isfinite(options.leafWidth))
    throw ParameterError("leaf width must be a positive number of mm, got " + std::to_string(options.leafWidth));
  if (options.workspace.empty() || !options.workspace.min.allFinite() || !options.workspace.max.allFinite())
    throw ParameterError("workspace box is empty or not finite");
  const double cells = (options.workspace.extent() / options.leafWidth).maxCoeff();
  if (cells >= double(1 << 20))
    throw ParameterError("leaf width " + std::to_string(options.leafWidth) + " mm is too small for a workspace " +
                         std::to_string(options.workspace.extent().maxCoeff()) +
                         " mm wide (more than 2^20 leaves per axis)");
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
