// Beyond the paper (its future work, Section 5): scans that need neither --kappa nor the mesh's
// curvature, compared with the uniform Eq. (3) leaf from the user's kappa and from `--auto-leaf`.
// Modes per piece: "kappa" (Eq. 3, the piece's analytic kappa), "auto-leaf" (Eq. 3, the mesh's robust
// curvature), "proximity" (`csfa scan --online`: ball memory of radius d / sqrt(2)), and "replay", the
// two-pass scheme below.
//
// The Fig. 10 sweep (fig10_leaf_sweep.cpp) shows that the flood fill keeps going up to w ~ d; Eq. (3)'s
// sqrt(3) is a worst case (a step along a leaf diagonal) that costs an over-sampling of ~3. So:
//   pass 1  CSFA with a wide leaf w = d: about one point per d^2, a few holes where steps aliased.
//   online  principal curvatures from the measured points and normals of pass 1 only
//           (csfa/curvature/normal_curvatures.h); kappa_hat = their 99.5% quantile of max |k|.
//   pass 2  CSFA again with the Eq. (3) leaf for kappa_hat, replayed over what pass 1 measured: a
//           hypothesis with a known point within 0.75 d (more than the d / sqrt(2) a perfect d-raster
//           leaves between its points) is answered from memory without moving the sensor; only the
//           others are probed. So pass 2 probes exactly the holes, at the safe leaf, and terminates by
//           the planner's consuming rule.
// Inputs: none (generated pieces: bowl, sphere, saddle, doubly-curved aerofoil; d = 3 mm). Outputs in
// --out (default experiments-out/online_leaf): online_leaf.csv (one row per piece and mode: kappa used,
// leaf, coverage, largest gap, points, over-sampling, sensor probes; for replay also the pass-2 probes
// and the coverage after pass 1) and the replay clouds <piece>_replay.ply.
// Command (from the build folder, about a minute):
//   ./experiments/online_leaf --out ../experiments-out/online_leaf
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "csfa/curvature/normal_curvatures.h"
#include "csfa/curvature/principal_curvatures.h"
#include "csfa/io/scan_files.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/metrics/coverage.h"
#include "csfa/planner/csfa.h"
#include "csfa/planner/leaf_width.h"
#include "csfa/raycast/embree_scene.h"
#include "csfa/scan/drive.h"
#include "csfa/scan/simulated_scan.h"
#include "csfa/sensor/tri_laser.h"

namespace {

// Known points, bucketed by cubes of edge `cell`, for "is a point within `cell` of here?".
class KnownPoints {
 public:
  explicit KnownPoints(double cell) : cell_(cell) {}
  void add(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    cells_[pack(index(p))].push_back(points_.size());
    points_.push_back(p);
    normals_.push_back(n);
  }
  // Index of the nearest known point within `cell_`, or -1.
  long nearest(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = index(p);
    long best = -1;
    double bestD = cell_ * cell_;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(pack(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const std::size_t j : it->second) {
            const double d = (points_[j] - p).squaredNorm();
            if (d <= bestD && (best < 0 || d < bestD || static_cast<long>(j) < best)) {
              bestD = d;
              best = static_cast<long>(j);
            }
          }
        }
    return best;
  }
  const Eigen::Vector3d& point(long i) const { return points_[i]; }
  const Eigen::Vector3d& normal(long i) const { return normals_[i]; }

 private:
  Eigen::Vector3i index(const Eigen::Vector3d& p) const { return (p / cell_).array().floor().cast<int>(); }
  static std::uint64_t pack(const Eigen::Vector3i& c) {
    auto u = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v) & 0x1fffffu); };
    return u(c.x()) | (u(c.y()) << 21) | (u(c.z()) << 42);
  }
  double cell_;
  std::vector<Eigen::Vector3d> points_, normals_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

struct Outcome {
  std::string mode;
  double kappa = 0.0, leaf = 0.0;
  std::size_t probes = 0;
  std::size_t repairProbes = 0;         // replay: pass-2 probes (the holes of pass 1)
  double firstCoverage = std::nan("");  // replay: coverage after pass 1
  csfa::CoverageReport coverage;
  std::vector<Eigen::Vector3d> points, normals;
};

// Pass 2's sensor: a target with a known point within `radius` is answered from memory without moving
// the sensor; only the others are measured (and become known). The target is where the pose looks:
// stand-off along the beam from the sensor.
class KnownOrMeasured : public csfa::Sensor {
 public:
  KnownOrMeasured(csfa::Sensor& inner, double radius, Outcome& out)
      : inner_(inner), known_(radius), out_(out) {
    for (std::size_t i = 0; i < out.points.size(); ++i) known_.add(out.points[i], out.normals[i]);
  }
  std::optional<csfa::Measurement> measure(const csfa::SensorPose& pose) override {
    const Eigen::Vector3d target = pose.origin + inner_.standoff() * pose.axis;
    const long near = known_.nearest(target);
    if (near >= 0) return csfa::Measurement{known_.point(near), known_.normal(near)};
    const std::optional<csfa::Measurement> m = inner_.measure(pose);
    ++out_.probes;
    ++out_.repairProbes;
    if (m) {
      known_.add(m->point, m->normal);
      out_.points.push_back(m->point);
      out_.normals.push_back(m->normal);
    }
    return m;
  }
  double standoff() const override { return inner_.standoff(); }

 private:
  csfa::Sensor& inner_;
  KnownPoints known_;
  Outcome& out_;
};

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// One simulateScan() run: kappa given, --auto-leaf, or `csfa scan --online` (proximity memory).
Outcome single(const csfa::TriangleMesh& mesh, double step, const std::string& mode,
               std::optional<double> kappa, bool autoLeaf, bool proximity) {
  csfa::SimulatedScanOptions o;
  o.step = step;
  o.kappa = kappa;
  o.autoLeaf = autoLeaf;
  o.online = proximity;
  const csfa::SimulatedScan s = csfa::simulateScan(mesh, o);
  Outcome out;
  out.mode = mode;
  out.kappa = s.kappa ? *s.kappa : std::nan("");
  out.leaf = s.leafWidth;
  out.probes = s.path.probes;
  out.coverage = s.coverage;
  return out;
}

Outcome replay(const csfa::TriangleMesh& mesh, double step) {
  // Pass 1: the wide leaf.
  csfa::SimulatedScanOptions o;
  o.step = step;
  o.leafWidth = step;
  o.evaluate = false;
  const csfa::SimulatedScan first = csfa::simulateScan(mesh, o);

  // Online curvature from the measured normals only.
  const csfa::NormalCurvatures k =
      csfa::curvaturesFromNormals(first.scan.points, first.scan.normals, {std::max(10.0, 3 * step), 5});
  Outcome out;
  out.mode = "replay";
  out.kappa = csfa::normalCurvatureQuantile(k, csfa::kRobustCurvatureQuantile);
  out.leaf = csfa::leafWidthForCurvature(step, out.kappa);
  out.probes = first.path.probes;
  out.points = first.scan.points;
  out.normals = first.scan.normals;

  // Pass 2: the safe leaf, replayed over the known points; the same sensor model, its own noise seed.
  csfa::CsfaOptions planner;
  planner.step = step;
  planner.leafWidth = out.leaf;
  planner.workspace = first.workspace;
  const csfa::EmbreeScene scene(mesh);
  csfa::SensorModelOptions sensorOptions = o.sensor;
  sensorOptions.beams.seed = o.sensor.beams.seed + 1;
  const std::unique_ptr<csfa::Sensor> laser = csfa::makeSensor(scene, sensorOptions);
  KnownOrMeasured sensor(*laser, 0.75 * step, out);
  csfa::CsfaPlanner p(planner);
  csfa::drive(p, sensor, first.start);
  csfa::CoverageOptions c;
  c.step = step;
  c.rimBand = o.sensor.beams.beamRadius;
  out.firstCoverage = csfa::evaluateCoverage(mesh, first.scan.points, c).coverage;
  out.coverage = csfa::evaluateCoverage(mesh, out.points, c);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Online curvature: a scan that needs no kappa, against the uniform Eq. (3) leaf"};
  std::string out = "experiments-out/online_leaf";
  std::vector<std::string> pieces = {"bowl", "sphere", "saddle", "doubly_curved_aerofoil"};
  double step = 3.0;
  app.add_option("--out", out, "Output folder")->default_val(out);
  app.add_option("--pieces", pieces, "Test pieces")->delimiter(',');
  app.add_option("--step", step, "Step d, mm")->default_val(3.0);
  CLI11_PARSE(app, argc, argv);
  try {
    std::filesystem::create_directories(out);
    std::ostringstream table;
    table << "piece,mode,kappa_per_mm,leaf_mm,coverage,largest_gap_mm,gap_over_d,points,over_sampling,probes,"
             "repair_probes,pass1_coverage\n";
    for (const std::string& name : pieces) {
      const csfa::TriangleMesh mesh = csfa::meshes::makePiece(name);
      const double kappa = csfa::meshes::pieceInfo(name).kappaMax;
      std::vector<Outcome> rows;
      rows.push_back(single(mesh, step, "kappa", kappa, false, false));
      rows.push_back(single(mesh, step, "auto-leaf", std::nullopt, true, false));
      rows.push_back(single(mesh, step, "proximity", std::nullopt, false, true));
      rows.push_back(replay(mesh, step));
      for (const Outcome& r : rows) {
        table << name << ',' << r.mode << ',' << (std::isnan(r.kappa) ? std::string() : fixed(r.kappa, 6))
              << ',' << fixed(r.leaf, 4) << ',' << fixed(r.coverage.coverage, 6) << ','
              << fixed(r.coverage.largestGap, 3) << ',' << fixed(r.coverage.largestGap / step, 3) << ','
              << r.coverage.points << ',' << fixed(r.coverage.overSampling, 4) << ',' << r.probes << ','
              << r.repairProbes << ','
              << (std::isnan(r.firstCoverage) ? std::string() : fixed(r.firstCoverage, 6)) << '\n';
        std::fprintf(stderr,
                     "online_leaf: %-24s %-9s coverage %8.4f%%  gap %.2f d  over-sampling %.3f  probes %zu\n",
                     name.c_str(), r.mode.c_str(), 100 * r.coverage.coverage, r.coverage.largestGap / step,
                     r.coverage.overSampling, r.probes);
      }
      csfa::writePointCloudPly(std::filesystem::path(out) / (name + "_replay.ply"), rows.back().points,
                               rows.back().normals);
    }
    csfa::writeText(std::filesystem::path(out) / "online_leaf.csv", table.str());
    std::cout << table.str();
  } catch (const std::exception& e) {
    std::cerr << "online_leaf: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
