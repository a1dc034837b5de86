// The true-collision check of a robot scan (robot/collision_model.h): the culled per-body advancement
// against the reference path (every body queried at every sample with exact FCL pruning, one sweep
// bound for the whole arm), on the same moves in the same process. Workload: `csfa scan --piece P
// --online --robot ur10e --base -650,0,-300` (the README's and the experiments' base), the moves the
// motion policy decided, checked against P's mesh.
//
//   build/bin/csfa_collision_bench                      # the flat plate and the bowl
//   build/bin/csfa_collision_bench --benchmark_filter=plate
// The reference costs about 0.3 s per configuration, so it runs on the scan's first moves only; the
// culled check runs on the same moves (the ratio) and on the whole scan. Counters: samples (configurations
// checked per iteration) and us_per_sample.
#include <benchmark/benchmark.h>

#include <map>
#include <string>

#include "csfa/meshes/test_pieces.h"
#include "csfa/robot/collision_model.h"
#include "csfa/scan/simulated_scan.h"

namespace {

struct Workload {
  csfa::TriangleMesh mesh;
  csfa::ArmObstacle obstacle;
  csfa::Ur10e robot;
  std::vector<csfa::RobotMove> moves;
};

const Workload& workload(const std::string& piece) {
  static std::map<std::string, Workload> cache;
  auto it = cache.find(piece);
  if (it != cache.end()) return it->second;
  csfa::TriangleMesh mesh = csfa::meshes::makePiece(piece);
  csfa::SimulatedScanOptions o;
  o.online = true;
  o.evaluate = false;
  o.robot.model = "ur10e";
  o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(-650.0, 0.0, -300.0));
  const csfa::SimulatedScan scan = csfa::simulateScan(mesh, o);
  csfa::ArmObstacle obstacle = csfa::ArmObstacle::fromMesh(mesh);
  return cache
      .emplace(piece, Workload{std::move(mesh), std::move(obstacle), csfa::Ur10e(csfa::ur10eOptions(o.robot)),
                               scan.robot->moves})
      .first->second;
}

// `moves` = 0: the whole scan.
void checkBench(benchmark::State& state, const std::string& piece, bool reference, std::size_t moves) {
  const Workload& w = workload(piece);
  std::vector<csfa::RobotMove> subset = w.moves;
  if (moves > 0 && moves < subset.size()) subset.resize(moves);
  const csfa::ArmGeometry geometry;
  std::size_t samples = 0;
  for (auto _ : state) {
    const csfa::ScanCollisions c = csfa::checkMoves(w.obstacle, w.robot, subset, geometry, {reference});
    samples = c.samples;
    benchmark::DoNotOptimize(c.minClearance);
  }
  state.counters["moves"] = static_cast<double>(subset.size());
  state.counters["samples"] = static_cast<double>(samples);
  state.counters["us_per_sample"] =
      benchmark::Counter(static_cast<double>(samples) * 1e-6,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

constexpr std::size_t kFirstMoves = 12;
BENCHMARK_CAPTURE(checkBench, plate_first12_reference, "flat_plate", true, kFirstMoves)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(checkBench, plate_first12_culled, "flat_plate", false, kFirstMoves)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(checkBench, plate_whole_scan_culled, "flat_plate", false, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(checkBench, bowl_first12_reference, "bowl", true, kFirstMoves)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(checkBench, bowl_first12_culled, "bowl", false, kFirstMoves)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(checkBench, bowl_whole_scan_culled, "bowl", false, 0)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
