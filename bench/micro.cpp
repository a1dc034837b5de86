// Google Benchmark view of the workloads in workloads.h: visited-memory backends on a recorded bowl
// trace, EmbreeScene::intersect3 vs three intersect() calls, full CSFA steps (on the bowl, and on the
// large plate: *_Plate_*), and the raster's fit (Raster_Grid). The JSON report (report.cpp) holds the
// target numbers; this is for profiling one piece at a time:
//   build/bin/csfa_microbench --benchmark_filter=Memory
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <memory>
#include <numeric>
#include <random>

#include "csfa/metrics/accuracy.h"
#include "csfa/planner/raster_path.h"
#include "workloads.h"

namespace csfa::bench {
namespace {

struct Recorded {
  Part part;
  CsfaOptions options;
  ScanResult scan;
  std::vector<MemoryCall> calls;
  std::unique_ptr<EmbreeScene> scene;
};

// parts()[i], scanned once: 0 the large plate, 1 the bowl.
const Recorded& recorded(std::size_t i) {
  static std::map<std::size_t, Recorded> cache;
  auto it = cache.find(i);
  if (it != cache.end()) return it->second;
  Recorded out{parts()[i], {}, {}, {}, {}};
  out.options = plannerOptions(out.part, MemoryBackend::Hash);
  out.scene = std::make_unique<EmbreeScene>(out.part.mesh);
  TriLaser sensor(*out.scene, {});
  out.scan = scanOnce(sensor, startOf(out.part), out.options);
  out.calls = memoryTrace(out.scan, out.options.step, out.options.workspace);
  return cache.emplace(i, std::move(out)).first->second;
}
constexpr std::size_t kPlate = 0, kBowl = 1;
const Recorded& bowl() { return recorded(kBowl); }

void memoryTraceBench(benchmark::State& state, MemoryBackend backend) {
  const Recorded& r = bowl();
  for (auto _ : state) {
    auto memory = makeVisitedMemory({r.options.leafWidth, r.options.workspace, backend});
    benchmark::DoNotOptimize(replay(*memory, r.calls));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * r.scan.probeCount()));
  state.SetLabel("items = CSFA steps");
}
BENCHMARK_CAPTURE(memoryTraceBench, Memory_Octree, MemoryBackend::Octree)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(memoryTraceBench, Memory_Hash, MemoryBackend::Hash)->Unit(benchmark::kMillisecond);

// The same trace with each probe's four neighbour look-ups as one occupiedMany().
void memoryBatchedBench(benchmark::State& state, MemoryBackend backend) {
  const Recorded& r = bowl();
  for (auto _ : state) {
    auto memory = makeVisitedMemory({r.options.leafWidth, r.options.workspace, backend});
    benchmark::DoNotOptimize(replayBatched(*memory, r.calls));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * r.scan.probeCount()));
  state.SetLabel("items = CSFA steps");
}
BENCHMARK_CAPTURE(memoryBatchedBench, Memory_Octree_Batched, MemoryBackend::Octree)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(memoryBatchedBench, Memory_Hash_Batched, MemoryBackend::Hash)
    ->Unit(benchmark::kMillisecond);

void castBench(benchmark::State& state, bool three, std::size_t part) {
  const Recorded& r = recorded(part);
  const EmbreeScene& scene = *r.scene;
  const TriLaserOptions o;
  std::vector<SensorPose> poses;  // rebuilt from the compact records once, outside the timing
  for (const ProbeRecord& probe : r.scan.probeRecords()) poses.push_back(probe.pose);
  for (auto _ : state) {
    std::size_t hits = 0;
    for (const SensorPose& pose : poses) {
      Ray rays[3];
      beams(pose, o, rays);
      if (three) {
        std::optional<RayHit> h[3];
        scene.intersect3(rays, h);
        hits += h[0].has_value() + h[1].has_value() + h[2].has_value();
      } else {
        for (const Ray& ray : rays) hits += scene.intersect(ray).has_value();
      }
    }
    benchmark::DoNotOptimize(hits);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * r.scan.probeCount()));
  state.SetLabel("items = sensor poses");
}
BENCHMARK_CAPTURE(castBench, RayCast_Intersect3, true, kBowl)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(castBench, RayCast_Plate_Intersect3, true, kPlate)->Unit(benchmark::kMillisecond);

// The same poses, `group` consecutive ones at a time (3 group rays) through intersectMany: Embree
// packets of up to 16 rays.
void packetBench(benchmark::State& state) {
  const Recorded& r = bowl();
  const EmbreeScene& scene = *r.scene;
  const TriLaserOptions o;
  const auto group = static_cast<std::size_t>(state.range(0));
  std::vector<Ray> rays(3 * group);
  std::vector<std::optional<RayHit>> hits(3 * group);
  for (auto _ : state) {
    std::size_t count = 0;
    for (std::size_t first = 0; first < r.scan.probeCount(); first += group) {
      const std::size_t n = std::min(group, r.scan.probeCount() - first);
      for (std::size_t i = 0; i < n; ++i) {
        Ray three[3];
        beams(r.scan.probe(first + i).pose, o, three);
        std::copy(three, three + 3, rays.begin() + 3 * i);
      }
      scene.intersectMany(std::span(rays).first(3 * n), hits);
      for (std::size_t i = 0; i < 3 * n; ++i) count += hits[i].has_value();
    }
    benchmark::DoNotOptimize(count);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * r.scan.probeCount()));
  state.SetLabel("items = sensor poses");
}
BENCHMARK(packetBench)->Name("RayCast_Packet")->Arg(1)->Arg(2)->Arg(4)->Arg(5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(castBench, RayCast_Intersect1x3, false, kBowl)->Unit(benchmark::kMillisecond);

// Full CSFA steps, with the tri-laser's speculative packet casts of pushed targets (Sensor::prefetch)
// or with every beam cast at probe time.
void scanBench(benchmark::State& state, bool speculative, std::size_t part) {
  const Recorded& r = recorded(part);
  const EmbreeScene& scene = *r.scene;
  std::size_t steps = 0;
  TriLaserOptions o;
  o.speculative = speculative;
  for (auto _ : state) {
    TriLaser sensor(scene, o);
    steps += scanOnce(sensor, startOf(r.part), r.options).probeCount();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(steps));
  state.SetLabel("items = CSFA steps");
}
BENCHMARK_CAPTURE(scanBench, Scan_Speculative, true, kBowl)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(scanBench, Scan_AtProbeTime, false, kBowl)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(scanBench, Scan_Plate_AtProbeTime, false, kPlate)->Unit(benchmark::kMillisecond);

// The drive loop and the planner alone (workloads.h, ReplaySensor): what a step costs besides the beams.
void replayBench(benchmark::State& state, std::size_t part) {
  const Recorded& r = recorded(part);
  static std::map<std::size_t, std::vector<std::optional<Measurement>>> readings;
  if (!readings.count(part)) readings[part] = recordReadings(*r.scene, r.part, r.options);
  std::size_t steps = 0;
  for (auto _ : state) {
    ReplaySensor sensor(readings[part]);
    steps += scanOnce(sensor, startOf(r.part), r.options).probeCount();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(steps));
  state.SetLabel("items = CSFA steps");
}
BENCHMARK_CAPTURE(replayBench, Planner_Replay, kBowl)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(replayBench, Planner_Plate_Replay, kPlate)->Unit(benchmark::kMillisecond);

// The accuracy report's statistics over 1e7 values (its distances): errorStats (a radix sort of the
// values) against the std::sort it replaced, the same figures.
const std::vector<double>& errorValues() {
  static const std::vector<double> v = [] {
    std::mt19937_64 rng(3);
    std::exponential_distribution<double> e(100.0);
    std::vector<double> out(10'000'000);
    for (double& x : out) x = e(rng);
    return out;
  }();
  return v;
}
void errorStatsBench(benchmark::State& state, bool radix) {
  const std::vector<double>& v = errorValues();
  for (auto _ : state) {
    if (radix) {
      benchmark::DoNotOptimize(errorStats(v).mean);
    } else {
      std::vector<double> sorted = v;
      std::sort(sorted.begin(), sorted.end());
      benchmark::DoNotOptimize(std::accumulate(sorted.begin(), sorted.end(), 0.0));
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * v.size()));
}
BENCHMARK_CAPTURE(errorStatsBench, ErrorStats_Radix, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(errorStatsBench, ErrorStats_StdSort, false)->Unit(benchmark::kMillisecond);

// `csfa raster`'s fit on a flat square grid of side x side points at pitch d = 1 mm (one chart): how
// the raster grows with the cloud (README, "Raster path"); items are points.
void rasterBench(benchmark::State& state) {
  const auto side = static_cast<int>(state.range(0));
  std::vector<Eigen::Vector3d> points, normals;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      points.emplace_back(i, j, 0.0);
      normals.emplace_back(Eigen::Vector3d::UnitZ());
    }
  RasterOptions o;
  o.spacing = 1.0;
  for (auto _ : state) benchmark::DoNotOptimize(rasterPath(points, normals, o).points.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * points.size()));
}
BENCHMARK(rasterBench)->Name("Raster_Grid")->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace csfa::bench

BENCHMARK_MAIN();
