// csfa-bench-report: the numbers of the performance targets as one JSON object on stdout (run by
// `csfa bench --json`). Every figure comes with a baseline measured in this process on the same data:
//   scan         full CSFA steps/s vs a loop over the same sensor poses doing only the three ray casts;
//   raycast      rtcIntersect4 packet (EmbreeScene::intersect3) vs three rtcIntersect1 (intersect());
//   memory       ns per step replaying a recorded scan's memory calls, bytes per cell at 1e6 / 1e7
//                cells, hash vs PCL octree;
//   ground_truth nearest-distance queries per GT point at 1e5..1e7 samples, nanoflann (the library)
//                vs PCL KdTreeFLANN (the previous implementation), one thread and all threads.
// Usage: csfa-bench-report [--quick]   (--quick: smaller sizes, for a smoke run)
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "csfa/mesh/sample.h"
#include "csfa/metrics/coverage.h"
#include "workloads.h"

namespace csfa::bench {
namespace {

std::size_t residentBytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * 4096;
}

// Best of `reps` wall times of f().
template <class F>
double best(int reps, F&& f) {
  double t = 1e300;
  for (int r = 0; r < reps; ++r) {
    const double t0 = now();
    f();
    t = std::min(t, now() - t0);
  }
  return t;
}

struct ScanRun {
  ScanResult result;
  CsfaOptions options;
  std::string name;
};

nlohmann::json scanSection(const std::vector<Part>& parts, std::vector<ScanRun>& runs) {
  nlohmann::json out = nlohmann::json::object();
  for (const Part& part : parts) {
    const EmbreeScene scene(part.mesh);
    const TriLaserOptions sensorOptions;
    const CsfaOptions options = plannerOptions(part, MemoryBackend::Hash);
    ScanResult result;
    const double scanSeconds = best(2, [&] {
      TriLaser sensor(scene, sensorOptions);
      result = runCsfa(sensor, startOf(part), options);
    });
    const std::size_t steps = result.probes.size();
    std::size_t hitCount = 0;
    auto castPacket = [&] {
      for (const ProbeRecord& probe : result.probes) {
        Ray rays[3];
        beams(probe.pose, sensorOptions, rays);
        std::optional<RayHit> hits[3];
        scene.intersect3(rays, hits);
        hitCount += hits[0].has_value() + hits[1].has_value() + hits[2].has_value();
      }
    };
    auto castSingle = [&] {
      for (const ProbeRecord& probe : result.probes) {
        Ray rays[3];
        beams(probe.pose, sensorOptions, rays);
        for (const Ray& r : rays) hitCount += scene.intersect(r).has_value();
      }
    };
    const double packetSeconds = best(3, castPacket);
    const double singleSeconds = best(3, castSingle);
    out[part.name] = {
        {"triangles", part.mesh.faces.size()},
        {"step_mm", part.step},
        {"leaf_mm", options.leafWidth},
        {"steps", steps},
        {"points", result.points.size()},
        {"scan_s", scanSeconds},
        {"steps_per_s", steps / scanSeconds},
        {"raycast_only_poses_per_s", steps / packetSeconds},
        {"raycast_only_rays_per_s", 3.0 * steps / packetSeconds},
        {"scan_vs_raycast", (steps / scanSeconds) / (steps / packetSeconds)},
        {"raycast_rtcIntersect1x3_poses_per_s", steps / singleSeconds},
        {"packet_vs_single", singleSeconds / packetSeconds},
        {"checksum_hits", hitCount},
    };
    runs.push_back({std::move(result), options, part.name});
  }
  return out;
}

// Planar sheet of `cells` leaves (a scanned surface): inserts, then a look-up of every cell.
nlohmann::json fill(MemoryBackend backend, std::size_t cells) {
  const auto side = static_cast<std::size_t>(std::ceil(std::sqrt(double(cells))));
  const double w = 1.0;
  MemoryOptions o{w, Aabb{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(side * w, side * w, 10 * w)}, backend};
  const std::size_t rss0 = residentBytes();
  auto memory = makeVisitedMemory(o);
  std::size_t n = 0;
  const double t0 = now();
  for (std::size_t j = 0; j < side && n < cells; ++j)
    for (std::size_t i = 0; i < side && n < cells; ++i, ++n) memory->occupy({(i + 0.5) * w, (j + 0.5) * w, 5.5 * w});
  const double insertSeconds = now() - t0;
  const std::size_t rss1 = residentBytes();
  std::size_t found = 0;
  const double t1 = now();
  for (std::size_t j = 0; j < side; ++j)
    for (std::size_t i = 0; i < side; ++i) found += memory->occupied({(i + 0.5) * w, (j + 0.5) * w, 5.5 * w});
  const double lookupSeconds = now() - t1;
  return {{"cells", memory->occupiedLeaves()},
          {"bytes_per_cell", double(memory->bytes()) / double(memory->occupiedLeaves())},
          {"rss_bytes_per_cell", double(rss1 > rss0 ? rss1 - rss0 : 0) / double(memory->occupiedLeaves())},
          {"insert_ns", 1e9 * insertSeconds / double(n)},
          {"lookup_ns", 1e9 * lookupSeconds / double(side * side)},
          {"found", found}};
}

nlohmann::json memorySection(const std::vector<ScanRun>& runs, bool quick) {
  nlohmann::json out = nlohmann::json::object();
  for (const ScanRun& run : runs) {
    const auto calls = memoryTrace(run.result, run.options.step, run.options.workspace);
    const std::size_t steps = run.result.probes.size();
    double ns[2] = {0, 0};
    std::size_t bytes[2] = {0, 0};
    const MemoryBackend backends[2] = {MemoryBackend::Octree, MemoryBackend::Hash};
    for (int b = 0; b < 2; ++b) {
      ns[b] = 1e9 / double(steps) * best(2, [&] {
        auto memory = makeVisitedMemory({run.options.leafWidth, run.options.workspace, backends[b]});
        replay(*memory, calls);
        bytes[b] = memory->bytes() / std::max<std::size_t>(1, memory->occupiedLeaves());
      });
    }
    out["trace"][run.name] = {{"steps", steps},
                                {"calls", calls.size()},
                                {"octree_ns_per_step", ns[0]},
                                {"hash_ns_per_step", ns[1]},
                                {"speedup_vs_octree", ns[0] / ns[1]},
                                {"octree_bytes_per_cell", bytes[0]},
                                {"hash_bytes_per_cell", bytes[1]}};
  }
  for (std::size_t cells : quick ? std::vector<std::size_t>{100'000} : std::vector<std::size_t>{1'000'000, 10'000'000}) {
    const std::string key = std::to_string(cells);
    nlohmann::json octree = fill(MemoryBackend::Octree, cells);
    nlohmann::json hash = fill(MemoryBackend::Hash, cells);
    out["fill"][key] = {{"octree", octree},
                        {"hash", hash},
                        {"bytes_ratio_octree_over_hash",
                         octree["bytes_per_cell"].get<double>() / hash["bytes_per_cell"].get<double>()},
                        {"insert_speedup", octree["insert_ns"].get<double>() / hash["insert_ns"].get<double>()},
                        {"lookup_speedup", octree["lookup_ns"].get<double>() / hash["lookup_ns"].get<double>()}};
  }
  return out;
}

// The previous nearestDistances (PCL KdTreeFLANN on float, re-centred), kept here as the baseline.
std::vector<double> pclNearest(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& queries) {
  std::vector<double> out(queries.size());
  const Eigen::Vector3d origin = points.front();
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d q = points[i] - origin;
    (*cloud)[i] = pcl::PointXYZ(float(q.x()), float(q.y()), float(q.z()));
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  pcl::Indices index(1);
  std::vector<float> sqr(1);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const Eigen::Vector3d q = queries[i] - origin;
    tree.nearestKSearch(pcl::PointXYZ(float(q.x()), float(q.y()), float(q.z())), 1, index, sqr);
    out[i] = (points[index[0]] - queries[i]).norm();
  }
  return out;
}

nlohmann::json groundTruthSection(const Part& part, const ScanRun& run, bool quick) {
  nlohmann::json out = nlohmann::json::object();
  const auto& points = run.result.points;
  const std::vector<std::size_t> sizes =
      quick ? std::vector<std::size_t>{100'000} : std::vector<std::size_t>{100'000, 1'000'000, 10'000'000};
  for (std::size_t n : sizes) {
    nlohmann::json row;
    const double t0 = now();
    const SurfaceSamples truth = sampleSurface(part.mesh, {n, 1});
    row["sample_s"] = now() - t0;
    std::vector<double> mine, theirs;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      row["nearest_ns_per_point_1thread"] = 1e9 / double(n) * best(1, [&] { mine = nearestDistances(points, truth.points); });
      row["rim_ns_per_point_1thread"] =
          1e9 / double(n) * best(1, [&] { distancesToBoundary(part.mesh, truth.points, 1.0); });
      CoverageOptions c;
      c.step = part.step;
      c.rimBand = 5.0;
      c.samples = n;
      row["evaluate_coverage_s_1thread"] = best(1, [&] { evaluateCoverage(part.mesh, points, c); });
    }
    {
      CoverageOptions c;
      c.step = part.step;
      c.rimBand = 5.0;
      c.samples = n;
      row["evaluate_coverage_s"] = best(1, [&] { evaluateCoverage(part.mesh, points, c); });
    }
    row["nearest_ns_per_point"] = 1e9 / double(n) * best(1, [&] { nearestDistances(points, truth.points); });
    {
      row["pcl_nearest_ns_per_point_1thread"] = 1e9 / double(n) * best(1, [&] { theirs = pclNearest(points, truth.points); });
      double worst = 0.0;
      std::size_t differ = 0;
      for (std::size_t i = 0; i < n; ++i) {
        worst = std::max(worst, std::abs(mine[i] - theirs[i]));
        differ += mine[i] != theirs[i];
      }
      row["speedup_vs_pcl_1thread"] =
          row["pcl_nearest_ns_per_point_1thread"].get<double>() / row["nearest_ns_per_point_1thread"].get<double>();
      row["max_abs_difference_vs_pcl_mm"] = worst;
      row["points_differing_from_pcl"] = differ;
    }
    out[std::to_string(n)] = row;
  }
  out["scan_points"] = points.size();
  out["mesh"] = part.name;
  return out;
}

}  // namespace
}  // namespace csfa::bench

int main(int argc, char** argv) {
  using namespace csfa::bench;
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const double t0 = now();
  nlohmann::json report;
  report["cores"] = std::thread::hardware_concurrency();
  report["quick"] = quick;
  std::vector<Part> all = parts();
  if (quick) all.resize(2);
  std::vector<ScanRun> runs;
  report["scan"] = scanSection(all, runs);
  report["memory"] = memorySection(runs, quick);
  report["ground_truth"] = groundTruthSection(all[1], runs[1], quick);
  report["total_s"] = now() - t0;
  std::cout << report.dump() << "\n";
  return 0;
}
