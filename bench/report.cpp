// csfa-bench-report: the numbers of the performance targets as one JSON object on stdout (run by
// `csfa bench --json`). Every figure comes with a baseline measured in this process on the same data:
//   scan         full CSFA steps/s vs a loop over the same sensor poses doing only the three ray casts;
//   memory       ns per step replaying a recorded scan's memory calls, bytes per cell at 1e6 / 1e7
//                cells, hash vs PCL octree;
//   ground_truth nearest-distance queries per GT point at 1e5..1e7 samples, nanoflann (the library)
//                vs PCL KdTreeFLANN (the previous implementation), one thread and all threads.
//   curvature    jet-fitted principal curvatures (CGAL) per 1e5 mesh vertices vs the normal-based
//                estimator (curvature/normal_curvatures.h) on the same vertices, normals and radius;
//   order        the shortest probe order vs lifo on the bowl, and vs its former scan over the open list
//                (`csfa-bench-report --order` runs this section alone);
//   sweep        a meshes x steps x leaf widths sweep, serial vs all cores and vs two threads (results
//                must be identical).
//   scale        (with --scale) the 10^7-point plate by `csfa scan` in a child process: wall time,
//                peak memory and phases (see scaleSection).
// Usage: csfa-bench-report [--quick] [--scale]   (--quick: smaller sizes, for a smoke run)
//        csfa-bench-report --scan      (the scan and memory sections alone, memory fills at 1e5 cells)
//        csfa-bench-report --sweep     (the sweep section alone)
//        csfa-bench-report --order     (the order section alone)
//        csfa-bench-report --scale-run FOLDER [SIDE_MM STEP_MM]   (the scale section alone, into FOLDER)
// Anything else is one line on stderr and exit 2 (--help: the usage line on stdout).
#include <fcntl.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "csfa/curvature/normal_curvatures.h"
#include "csfa/curvature/principal_curvatures.h"
#include "csfa/error.h"
#include "csfa/io/ply_format.h"
#include "csfa/io/scan_files.h"
#include "csfa/mesh/load.h"
#include "csfa/mesh/sample.h"
#include "csfa/metrics/coverage.h"
#include "csfa/scan/simulated_scan.h"
#include "csfa/scan/sweep.h"
#include "planner/internal/open_list.h"
#include "workloads.h"

namespace csfa::bench {
namespace {

// Other work on the machine while measuring: the 1-minute load average.
double loadAverage() {
  std::ifstream load("/proc/loadavg");
  double one = 0.0;
  load >> one;
  return one;
}

// CPU time of this thread, s: unlike the wall time, not stretched by other work on the machine.
double cpuNow() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// CPU time of every thread of the process, s: the scan's and the helpers' it starts (the noise maker).
double processCpuNow() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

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
  std::string alias;  // Part::alias
};

nlohmann::json scanSection(const std::vector<Part>& parts, std::vector<ScanRun>& runs) {
  nlohmann::json out = nlohmann::json::object();
  for (const Part& part : parts) {
    const EmbreeScene scene(part.mesh);
    const TriLaserOptions sensorOptions;
    const CsfaOptions options = plannerOptions(part, MemoryBackend::Hash);
    ScanResult result;
    SpeculationStats speculation;
    double scanCpu = 0.0, scanProcessCpu = 0.0;
    const double scanSeconds = best(2, [&] {
      const double p0 = processCpuNow();
      const double c0 = cpuNow();
      {
        TriLaser sensor(scene, sensorOptions);
        result = scanOnce(sensor, startOf(part), options);
      }  // the sensor's noise maker stops with it
      const double c = cpuNow() - c0, p = processCpuNow() - p0;
      scanCpu = scanCpu == 0.0 ? c : std::min(scanCpu, c);
      scanProcessCpu = scanProcessCpu == 0.0 ? p : std::min(scanProcessCpu, p);
    });
    // The same scan with the beams of every newly pushed target cast ahead as one packet
    // (TriLaserOptions::speculative, Sensor::prefetch): what speculation gains, and what it wastes.
    TriLaserOptions speculative = sensorOptions;
    speculative.speculative = true;
    std::size_t speculativeProbes = 0;
    const double speculativeSeconds = best(2, [&] {
      TriLaser sensor(scene, speculative);
      speculativeProbes = scanOnce(sensor, startOf(part), options).probeCount();
      speculation = sensor.speculation();
    });
    const std::size_t steps = result.probeCount();
    std::size_t hitCount = 0;
    std::vector<SensorPose> poses;  // rebuilt from the compact records once, outside the timing
    poses.reserve(steps);
    for (const ProbeRecord& probe : result.probeRecords()) poses.push_back(probe.pose);
    auto castThree = [&] {
      for (const SensorPose& pose : poses) {
        Ray rays[3];
        beams(pose, sensorOptions, rays);
        std::optional<RayHit> hits[3];
        scene.intersect3(rays, hits);
        hitCount += hits[0].has_value() + hits[1].has_value() + hits[2].has_value();
      }
    };
    auto castEach = [&] {
      for (const SensorPose& pose : poses) {
        Ray rays[3];
        beams(pose, sensorOptions, rays);
        for (const Ray& r : rays) hitCount += scene.intersect(r).has_value();
      }
    };
    // Groups of four consecutive poses (12 rays) through intersectMany: Embree packets.
    auto castPackets = [&] {
      std::vector<Ray> rays(12);
      std::vector<std::optional<RayHit>> hits(12);
      for (std::size_t first = 0; first < steps; first += 4) {
        const std::size_t n = std::min<std::size_t>(4, steps - first);
        for (std::size_t i = 0; i < n; ++i) {
          Ray three[3];
          beams(result.probe(first + i).pose, sensorOptions, three);
          std::copy(three, three + 3, rays.begin() + 3 * i);
        }
        scene.intersectMany(std::span(rays).first(3 * n), hits);
        for (std::size_t i = 0; i < 3 * n; ++i) hitCount += hits[i].has_value();
      }
    };
    double threeCpu = 0.0;
    const double threeSeconds = best(3, [&] {
      const double c0 = cpuNow();
      castThree();
      threeCpu = threeCpu == 0.0 ? cpuNow() - c0 : std::min(threeCpu, cpuNow() - c0);
    });
    // The drive loop and the planner alone on this scan's readings (no casts, no noise): what bounds
    // steps_over_raycast. A step within 1.25x of the casts (0.8) leaves the planner, the memory and the
    // sensor's arithmetic a quarter of the casts' time.
    const std::vector<std::optional<Measurement>> readings = recordReadings(scene, part, options);
    std::size_t replaySteps = 0;
    const double replaySeconds = best(2, [&] {
      ReplaySensor replay(readings);
      replaySteps = scanOnce(replay, startOf(part), options).probeCount();
    });
    const double eachSeconds = best(3, castEach);
    const double packetSeconds = best(3, castPackets);
    out[part.name] = {
        {"triangles", part.mesh.faces.size()},
        {"step_mm", part.step},
        {"leaf_mm", options.leafWidth},
        {"steps", steps},
        {"points", result.points.size()},
        {"scan_s", scanSeconds},
        {"steps_per_s", steps / scanSeconds},
        {"raycast_only_poses_per_s", steps / threeSeconds},
        {"raycast_only_rays_per_s", 3.0 * steps / threeSeconds},
        {"scan_vs_raycast", (steps / scanSeconds) / (steps / threeSeconds)},
        {"raycast_intersect_x3_poses_per_s", steps / eachSeconds},
        {"checksum_hits", hitCount},
        {"steps_over_raycast", threeSeconds / scanSeconds},
        {"steps_over_raycast_cpu", threeCpu / scanCpu},
        {"steps_over_raycast_process_cpu", threeCpu / scanProcessCpu},
        {"raycast_ns_per_pose", 1e9 * threeSeconds / double(steps)},
        {"planner_replay_ns_per_step", 1e9 * replaySeconds / double(steps)},
        {"planner_replay_over_raycast", replaySeconds / threeSeconds},
        // What steps_over_raycast can reach while the casts and the planner run in turn, each reading
        // deciding the next pose: the casts over the casts plus the planner alone.
        {"steps_over_raycast_bound", threeSeconds / (threeSeconds + replaySeconds)},
        {"planner_replay_probes_equal", replaySteps == steps},
        {"speculative_scan_s", speculativeSeconds},
        {"speculation_speedup", scanSeconds / speculativeSeconds},
        {"speculative_probes_equal", speculativeProbes == steps},
        {"speculative_casts", speculation.cast},
        {"speculative_used", speculation.used},
        {"speculative_wasted", speculation.cast - speculation.used},
        {"speculative_wasted_fraction",
         speculation.cast ? double(speculation.cast - speculation.used) / double(speculation.cast) : 0.0},
        {"speculative_evicted", speculation.evicted},
        {"raycast_packet4_poses_per_s", steps / packetSeconds},
        {"packet4_over_intersect1x3", eachSeconds / packetSeconds},
    };
    if (!part.alias.empty()) out[part.alias] = out[part.name];
    runs.push_back({std::move(result), options, part.name, part.alias});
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
    for (std::size_t i = 0; i < side && n < cells; ++i, ++n)
      memory->occupy({(i + 0.5) * w, (j + 0.5) * w, 5.5 * w});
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
    const std::size_t steps = run.result.probeCount();
    double ns[2] = {0, 0}, batchedNs[2] = {0, 0};
    std::size_t bytes[2] = {0, 0};
    const MemoryBackend backends[2] = {MemoryBackend::Octree, MemoryBackend::Hash};
    for (int b = 0; b < 2; ++b) {
      ns[b] = 1e9 / double(steps) * best(2, [&] {
                auto memory = makeVisitedMemory({run.options.leafWidth, run.options.workspace, backends[b]});
                replay(*memory, calls);
                bytes[b] = memory->bytes() / std::max<std::size_t>(1, memory->occupiedLeaves());
              });
      // The same trace with each probe's four neighbour look-ups as one occupiedMany().
      batchedNs[b] =
          1e9 / double(steps) * best(2, [&] {
            auto memory = makeVisitedMemory({run.options.leafWidth, run.options.workspace, backends[b]});
            replayBatched(*memory, calls);
          });
    }
    const double octreeNs = std::min(ns[0], batchedNs[0]), fastNs = std::min(ns[1], batchedNs[1]);
    out["trace"][run.name] = {{"steps", steps},
                              {"calls", calls.size()},
                              {"octree_ns_per_step", ns[0]},
                              {"hash_ns_per_step", ns[1]},
                              {"speedup_vs_octree", ns[0] / ns[1]},
                              {"octree_bytes_per_cell", bytes[0]},
                              {"hash_bytes_per_cell", bytes[1]},
                              {"octree_batched_ns_per_step", batchedNs[0]},
                              {"hash_batched_ns_per_step", batchedNs[1]},
                              {"fast", batchedNs[1] < ns[1] ? "hash, batched look-ups" : "hash"},
                              {"octree_over_fast", octreeNs / fastNs}};
    if (!run.alias.empty()) out["trace"][run.alias] = out["trace"][run.name];
  }
  for (std::size_t cells :
       quick ? std::vector<std::size_t>{100'000} : std::vector<std::size_t>{1'000'000, 10'000'000}) {
    const std::string key = std::to_string(cells);
    nlohmann::json octree = fill(MemoryBackend::Octree, cells);
    nlohmann::json hash = fill(MemoryBackend::Hash, cells);
    out["fill"][key] = {
        {"octree", octree},
        {"hash", hash},
        {"bytes_ratio_octree_over_hash",
         octree["bytes_per_cell"].get<double>() / hash["bytes_per_cell"].get<double>()},
        {"insert_speedup", octree["insert_ns"].get<double>() / hash["insert_ns"].get<double>()},
        {"lookup_speedup", octree["lookup_ns"].get<double>() / hash["lookup_ns"].get<double>()}};
  }
  return out;
}

// The previous nearestDistances (PCL KdTreeFLANN on float, re-centred), kept here as the baseline.
std::vector<double> pclNearest(const std::vector<Eigen::Vector3d>& points,
                               const std::vector<Eigen::Vector3d>& queries) {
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
      row["nearest_ns_per_point_1thread"] =
          1e9 / double(n) * best(1, [&] { mine = nearestDistances(points, truth.points); });
      row["rim_ns_per_point_1thread"] =
          1e9 / double(n) * best(1, [&] { distancesToBoundary(part.mesh, truth.points, 1.0); });
      CoverageOptions c;
      c.step = part.step;
      c.rimBand = 5.0;
      c.samples = n;
      if (n <= 1'000'000)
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
    if (n <= 1'000'000) {  // PCL takes ~80 s at 1e7
      row["pcl_nearest_ns_per_point_1thread"] =
          1e9 / double(n) * best(1, [&] { theirs = pclNearest(points, truth.points); });
      double worst = 0.0;
      std::size_t differ = 0;
      for (std::size_t i = 0; i < n; ++i) {
        worst = std::max(worst, std::abs(mine[i] - theirs[i]));
        differ += mine[i] != theirs[i];
      }
      row["speedup_vs_pcl_1thread"] = row["pcl_nearest_ns_per_point_1thread"].get<double>() /
                                      row["nearest_ns_per_point_1thread"].get<double>();
      row["max_abs_difference_vs_pcl_mm"] = worst;
      row["points_differing_from_pcl"] = differ;
    }
    out[std::to_string(n)] = row;
  }
  out["scan_points"] = points.size();
  out["mesh"] = part.name;
  return out;
}

// The saddle split until it has at least 1e5 vertices (quick: 1e4).
nlohmann::json curvatureSection(bool quick) {
  TriangleMesh mesh = meshes::saddle();
  while (mesh.vertices.size() < (quick ? 10000u : 100000u)) mesh = subdivide(mesh);
  PrincipalCurvatures jet;
  const double jetSeconds = best(1, [&] { jet = principalCurvatures(mesh); });
  NormalCurvatureOptions no;
  no.radius = jet.radius;
  NormalCurvatures fromNormals;
  const double normalsSeconds =
      best(1, [&] { fromNormals = curvaturesFromNormals(mesh.vertices, jet.normals, no); });
  const double per = 1e5 / static_cast<double>(mesh.vertices.size());
  return {{"mesh", "saddle"},
          {"vertices", mesh.vertices.size()},
          {"radius_mm", jet.radius},
          {"seconds_per_1e5_vertices", jetSeconds * per},
          {"normals_seconds_per_1e5_vertices", normalsSeconds * per},
          {"jet_over_normals", jetSeconds / normalsSeconds},
          {"robust_max_jet_per_mm", summarizeCurvature(jet).robustMax},
          {"q995_normals_per_mm", normalCurvatureQuantile(fromNormals, 0.995)}};
}

// The shortest order against lifo on the bowl (d = 3 mm, Eq. 3 leaf, no metrics): planner + sensor
// seconds of each, and the shortest order with the scan over the whole open list it used before its
// grid index (planner/internal/open_list.h); both searches must give the same probes.
nlohmann::json orderSection(bool quick) {
  const TriangleMesh bowl = meshes::makePiece("bowl");
  SimulatedScanOptions o;
  o.step = 3.0;
  o.kappa = meshes::pieceInfo("bowl").kappaMax;
  o.evaluate = false;
  const int reps = quick ? 1 : 2;
  auto seconds = [&](ProbeOrder order, internal::NearestSearch search, SimulatedScan* keep) {
    internal::nearestSearchMode() = search;
    o.order = order;
    const double t = best(reps, [&] {
      SimulatedScan s = simulateScan(bowl, o);
      if (keep) *keep = std::move(s);
    });
    internal::nearestSearchMode() = internal::NearestSearch::Indexed;
    return t;
  };
  SimulatedScan indexed, linear;
  const double lifo = seconds(ProbeOrder::Lifo, internal::NearestSearch::Indexed, nullptr);
  const double shortest = seconds(ProbeOrder::Shortest, internal::NearestSearch::Indexed, &indexed);
  const double scan = seconds(ProbeOrder::Shortest, internal::NearestSearch::Linear, &linear);
  bool same = indexed.scan.probeCount() == linear.scan.probeCount();
  for (std::size_t i = 0; same && i < indexed.scan.probeCount(); ++i)
    same = indexed.scan.probe(i).target == linear.scan.probe(i).target;
  return {{"bowl",
           {{"lifo_s", lifo},
            {"shortest_s", shortest},
            {"shortest_linear_scan_s", scan},
            {"shortest_over_lifo", shortest / lifo},
            {"shortest_linear_scan_over_lifo", scan / lifo},
            {"index_speedup", scan / shortest},
            {"probes", indexed.scan.probeCount()},
            {"identical", same}}}};
}

bool sameResults(const std::vector<SimulatedScan>& a, const std::vector<SimulatedScan>& b) {
  bool same = a.size() == b.size();
  for (std::size_t i = 0; same && i < a.size(); ++i)
    same = a[i].scan.points == b[i].scan.points && a[i].scan.normals == b[i].scan.normals &&
           a[i].coverage.coverage == b[i].coverage.coverage && a[i].path.pathLength == b[i].path.pathLength;
  return same;
}

// Meshes x steps x leaf widths on one core (every pool limited to one thread), in turn on two cores
// (each case's evaluation and scene build free to use both), at once on two threads (what `csfa sweep`
// gets on a 2-core machine) and on all cores; identical results are required.
nlohmann::json sweepSection(bool quick) {
  std::vector<TriangleMesh> meshes = {meshes::saddle(), meshes::torus()};
  if (quick) meshes.resize(1);
  std::vector<SweepCase> cases;
  for (const TriangleMesh& m : meshes)
    for (double step : {2.0, 3.0})
      for (double leafScale : {1.0, 0.8}) {
        SweepCase c{&m, {}};
        c.options.step = step;
        c.options.leafWidth = leafScale * leafWidthForCurvature(step, 1.0 / 60.0);
        c.options.coverage.samples = 100000;
        cases.push_back(c);
      }
  std::vector<SimulatedScan> serial, caseSerial, two, parallel;
  // One untimed pass first: the process's first large allocations fault their pages in (about 1.5 s
  // of this sweep), and whichever phase ran first paid for them.
  sweep(cases, {true});
  // The one-core baseline: the cases one after another with every pool (TBB's, and Embree's BVH
  // build, which runs on TBB) limited to one thread. The cases one after another with each case free
  // to use both cores inside (its evaluation and scene build) is reported beside it.
  double serialSeconds = 0.0;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    serialSeconds = best(1, [&] { serial = sweep(cases, {false}); });
  }
  double caseSerialSeconds = 0.0;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    caseSerialSeconds = best(1, [&] { caseSerial = sweep(cases, {false}); });
  }
  double twoSeconds = 0.0;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    twoSeconds = best(1, [&] { two = sweep(cases, {true}); });
  }
  double parallelSeconds = twoSeconds;
  if (std::thread::hardware_concurrency() > 2)
    parallelSeconds = best(1, [&] { parallel = sweep(cases, {true}); });
  else
    parallel = two;
  std::size_t probes = 0;
  for (const SimulatedScan& s : serial) probes += s.scan.probeCount();
  return {{"runs", cases.size()},
          {"probes", probes},
          {"serial_s", serialSeconds},
          {"cases_in_turn_2_cores_s", caseSerialSeconds},
          {"two_cores_s", twoSeconds},
          {"parallel_s", parallelSeconds},
          {"speedup", serialSeconds / parallelSeconds},
          {"local_speedup_2_cores", serialSeconds / twoSeconds},
          {"cases_at_once_over_in_turn_2_cores", caseSerialSeconds / twoSeconds},
          {"identical",
           sameResults(serial, parallel) && sameResults(serial, two) && sameResults(serial, caseSerial)}};
}

// The scale target (`scale`): a 3.2 m x 3.2 m plate (50 mm mesh spacing) scanned at a 1 mm step with
// the online leaf, about 10^7 points, by the real command in a child process:
//   csfa scan --mesh FOLDER/plate.stl --step 1 --online --start 0,0,0 --format binary --quiet
//             --out FOLDER/out
// wall_s is that process from exec to exit: loading the mesh, the Embree scene, the scan (planner,
// tri-laser, visited memory, result storage), evaluation against the ground truth (coverage over 4e6
// samples, point and normal accuracy) and writing every file of the folder (points.ply and path.ply
// binary, path.csv, metrics.json, run.json) through the staged folder. peak_rss_mb is its peak resident
// set (wait4's ru_maxrss). The phases come from run.json (scan, evaluate) and the rest of the wall.
nlohmann::json scaleSection(const std::string& folder, double side, double step) {
  namespace fs = std::filesystem;
  const fs::path dir(folder);
  fs::create_directories(dir);
  writeStl(meshes::flatPlate(side, side, 50), dir / "plate.stl");
  const fs::path cli = fs::read_symlink("/proc/self/exe").parent_path() / "csfa";
  if (!fs::exists(cli)) throw std::runtime_error(cli.string() + " not found (the scale run needs the CLI)");
  std::vector<std::string> args{cli.string(), "scan",
                                "--mesh",     (dir / "plate.stl").string(),
                                "--step",     formatNumber(step),
                                "--online",   "--start",
                                "0,0,0",      "--format",
                                "binary",     "--quiet",
                                "--out",      (dir / "out").string()};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const double t0 = now();
  const pid_t child = ::fork();
  if (child < 0) throw std::runtime_error("fork failed");
  if (child == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, STDOUT_FILENO);  // the metrics line; read from metrics.json instead
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage usage {};
  if (::wait4(child, &status, 0, &usage) != child) throw std::runtime_error("wait4 failed");
  const double wall = now() - t0;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("the scale scan failed (" + args[0] + " scan ... exit " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  const auto readJson = [](const fs::path& f) {
    std::ifstream in(f);
    return nlohmann::json::parse(in);
  };
  const nlohmann::json metrics = readJson(dir / "out" / "metrics.json");
  const nlohmann::json run = readJson(dir / "out" / "run.json");
  const double scanS = run["timing_s"]["scan"], evalS = run["timing_s"]["evaluate"];
  nlohmann::json out;
  out["points"] = metrics["points"];
  out["probes"] = metrics["probes"];
  out["coverage"] = metrics["coverage"];
  out["wall_s"] = wall;
  out["peak_rss_mb"] = double(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB
  out["phases_s"] = {{"scan", scanS}, {"evaluate", evalS}, {"load_and_files", wall - scanS - evalS}};
  out["steps_per_s"] = double(metrics["probes"]) / scanS;
  out["bytes_per_probe_record"] = sizeof(CompactProbe);
  out["bytes_per_full_probe_record"] = sizeof(ProbeRecord);
  for (const char* f : {"points.ply", "path.ply", "path.csv"})
    out[std::string("bytes_") + f] = fs::file_size(dir / "out" / f);
  out["side_mm"] = side;
  out["step_mm"] = step;
  out["command"] = args;
  return out;
}

}  // namespace
}  // namespace csfa::bench

namespace {
constexpr const char* kUsage =
    "usage: csfa-bench-report [--quick] [--scale] | --scan | --sweep | --order | --scale-run FOLDER [SIDE_MM "
    "STEP_MM]";

// Whether the arguments are one of the forms of kUsage.
bool knownArguments(int argc, char** argv) {
  const std::vector<std::string> a(argv + 1, argv + argc);
  if (a.empty()) return true;
  if (a[0] == "--scale-run") return a.size() == 2 || a.size() == 4;
  if (a.size() == 1)
    return a[0] == "--quick" || a[0] == "--scale" || a[0] == "--scan" || a[0] == "--sweep" ||
           a[0] == "--order";
  return a.size() == 2 && a[0] == "--quick" && a[1] == "--scale";
}
}  // namespace

int main(int argc, char** argv) {
  using namespace csfa::bench;
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::cout << kUsage << "\n";
    return 0;
  }
  if (!knownArguments(argc, argv)) {  // before a minute of measuring, not after
    std::cerr << "csfa-bench-report: unknown arguments (" << kUsage << ")\n";
    return 2;
  }
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;  // [--quick] [--scale]
  if (argc > 2 && std::strcmp(argv[1], "--scale-run") == 0) {
    nlohmann::json r = {{"scale", scaleSection(argv[2], argc > 3 ? std::atof(argv[3]) : 3200.0,
                                               argc > 4 ? std::atof(argv[4]) : 1.0)}};
    r["cores"] = std::thread::hardware_concurrency();
    std::cout << r.dump() << "\n";
    return 0;
  }
  const bool withScale = argc > 1 && std::strcmp(argv[argc - 1], "--scale") == 0;
  if (argc > 1 && std::strcmp(argv[1], "--sweep") == 0) {
    nlohmann::json r{{"sweep", sweepSection(false)}};
    r["load_average_1min"] = loadAverage();
    std::cout << r.dump() << "\n";
    return 0;
  }
  if (argc > 1 && std::strcmp(argv[1], "--order") == 0) {
    std::cout << nlohmann::json{{"order", orderSection(false)}}.dump() << "\n";
    return 0;
  }
  if (argc > 1 && std::strcmp(argv[1], "--scan") == 0) {
    std::vector<ScanRun> runs;
    nlohmann::json r{{"scan", scanSection(parts(), runs)}};
    r["memory"] = memorySection(runs, true);
    r["load_average_1min"] = loadAverage();
    std::cout << r.dump() << "\n";
    return 0;
  }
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
  report["curvature"] = curvatureSection(quick);
  report["sweep"] = sweepSection(quick);
  report["order"] = orderSection(quick);
  if (withScale) {  // a minute or more, and 1.3 GB of files in a temporary folder
    const std::filesystem::path tmp =
        std::filesystem::temp_directory_path() / ("csfa-bench-scale-" + std::to_string(::getpid()));
    report["scale"] = scaleSection(tmp.string(), quick ? 800.0 : 3200.0, 1.0);
    std::filesystem::remove_all(tmp);
  }
  report["load_average_1min"] = loadAverage();
  report["total_s"] = now() - t0;
  std::cout << report.dump() << "\n";
  return 0;
}
