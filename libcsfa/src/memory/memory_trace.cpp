#include "csfa/memory/memory_trace.h"

#include "csfa/geometry/tangent_frame.h"

namespace csfa {

std::vector<MemoryCall> memoryTrace(const ScanResult& scan, double step, const Aabb& workspace) {
  std::vector<MemoryCall> calls;
  calls.reserve(scan.probeCount() + 5 * scan.points.size());
  std::size_t point = 0;
  for (const ProbeRecord& probe : scan.probeRecords()) {
    calls.push_back({MemoryCall::Kind::Occupy, probe.target});
    if (probe.outcome != ProbeOutcome::Surface) continue;
    const Eigen::Vector3d& p = scan.points[point];
    const TangentFrame f = tangentFrame(scan.normals[point]);
    ++point;
    calls.push_back({MemoryCall::Kind::Occupy, p});
    const Eigen::Vector3d directions[4] = {-f.x, f.x, -f.y, f.y};
    for (const Eigen::Vector3d& dir : directions) {
      const Eigen::Vector3d q = p + step * dir;
      if (workspace.contains(q)) calls.push_back({MemoryCall::Kind::Occupied, q});
    }
  }
  return calls;
}

std::vector<bool> replay(VisitedMemory& memory, const std::vector<MemoryCall>& calls) {
  std::vector<bool> answers(calls.size());
  for (std::size_t i = 0; i < calls.size(); ++i)
    answers[i] = calls[i].kind == MemoryCall::Kind::Occupy ? memory.occupy(calls[i].point)
                                                           : memory.occupied(calls[i].point);
  return answers;
}

std::vector<bool> replayBatched(VisitedMemory& memory, const std::vector<MemoryCall>& calls) {
  std::vector<bool> answers(calls.size());
  Eigen::Vector3d points[4];
  bool out[4];
  for (std::size_t i = 0; i < calls.size();) {
    if (calls[i].kind == MemoryCall::Kind::Occupy) {
      answers[i] = memory.occupy(calls[i].point);
      ++i;
      continue;
    }
    std::size_t n = 0;
    while (n < 4 && i + n < calls.size() && calls[i + n].kind == MemoryCall::Kind::Occupied) {
      points[n] = calls[i + n].point;
      ++n;
    }
    memory.occupiedMany(std::span<const Eigen::Vector3d>(points, n), std::span<bool>(out, n));
    for (std::size_t k = 0; k < n; ++k) answers[i + k] = out[k];
    i += n;
  }
  return answers;
}

}  // namespace csfa
