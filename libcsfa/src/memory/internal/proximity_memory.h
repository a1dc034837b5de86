#pragma once
#include <memory>

#include "csfa/memory/visited_memory.h"

namespace csfa::internal {

std::unique_ptr<VisitedMemory> makeProximityMemory(const MemoryOptions& options);

}  // namespace csfa::internal
