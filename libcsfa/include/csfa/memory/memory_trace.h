#pragma once
// The sequence of visited-memory calls a CSFA scan made, rebuilt from its result: per probe, occupy()
// of the hypothesis, then (Surface) occupy() of the measured point and occupied() of each of the four
// neighbour hypotheses inside the workspace (csfa.cpp, report()). Replaying it against two backends
// compares every answer; the bench replays it to time a backend on a real access pattern.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "csfa/memory/visited_memory.h"
#include "csfa/planner/csfa.h"

namespace csfa {

struct MemoryCall {
  enum class Kind : std::uint8_t { Occupied, Occupy } kind;
  Eigen::Vector3d point;  // mm
};

// `step` and `workspace` are the scan's CsfaOptions::step / workspace.
std::vector<MemoryCall> memoryTrace(const ScanResult& scan, double step, const Aabb& workspace);

// Runs the calls in order; answer i is occupied() or occupy()'s return value.
std::vector<bool> replay(VisitedMemory& memory, const std::vector<MemoryCall>& calls);
// The same, with each run of up to four consecutive occupied() calls (a probe's neighbour look-ups)
// made as one occupiedMany(); the answers are replay()'s.
std::vector<bool> replayBatched(VisitedMemory& memory, const std::vector<MemoryCall>& calls);

}  // namespace csfa
