#pragma once
#include <memory>

#include "csfa/memory/visited_memory.h"

namespace csfa::internal {

std::unique_ptr<VisitedMemory> makeOctreeMemory(const MemoryOptions& options);

}  // namespace csfa::internal
