// What a collision-free UR10e could measure at all, against what the avoiding scan measured: the upper
// bound behind the robot study's coverage (experiments/robot_study, notebooks-exports/robot).
//
// What it does: for every built-in test piece and robot base of the robot study, it runs the study's
// avoiding scan (`csfa scan --piece P --online --step D --robot ur10e --base B --check-collisions
// --motion-limit 0.5 --avoid-collisions`, creased pieces with the crease retries) and takes the
// ground-truth samples (the coverage sampling) it leaves uncovered. For each such sample p, with the
// normal n of the face it lies on, it searches the sensor poses aimed at p, on either side of the face:
// the axis tilted from n by 0, 5, ..., 60 deg towards 24 directions evenly round it, at stand-offs 30,
// 27 and 33 mm (inside the tri-laser's 30 +- 5 mm window). A pose counts when
//   - the tri-laser reads there (the simulated sensor of the scan, its noise and window) and the point it
//     reads lies within d of p (what makes p covered), and
//   - some joint configuration of the UR10e at that tool pose (every IK branch within the joint limits)
//     has the whole arm and head clear of the true mesh by a clearance: counted for each of
//     --clearances (default 0.5 mm, the contact tolerance; 5 mm; 10 mm, the avoidance's margin).
// Only the measuring pose is checked, not a path to it. So a sample no searched pose reaches is one no
// collision-free scan could cover from those poses, and the coverage bound (the avoiding scan's covered
// samples plus the uncovered ones a clear pose reaches) is what such a scan could at most cover, within
// the poses searched; a finer search could only add to it. Samples the avoiding scan covered count as
// reachable: its measuring configurations touch nothing (the robot study's 0 collisions).
//
// Inputs: none. Outputs, in --out (default notebooks-exports/robot): reach.csv and reach.md, one row per
// (piece, base): non-rim samples, the avoiding scan's coverage, its uncovered samples, how many of them a
// pose clear by each clearance measures, the coverage bound each gives, and the share of the surface no
// searched pose clear by the first clearance measures (no_clear_pose). Rows run in parallel (TBB); each is
// deterministic. With --samples also reach_samples.csv: one line per uncovered sample (piece, base, x, y,
// z mm, the best clearance of a measuring pose for it, mm, 0 when none reads it or none is clear, and
// that pose's tilt, deg, and side: 0 the face normal's, 1 the other). The search stops at the first pose
// clear by the largest of --clearances, so a clearance at or above it is that pose's, not the best.
//
// Command (from the build folder; several minutes on two cores, most of it the stiffened panel):
//   ./experiments/reach_study --threads 2 --out ../notebooks-exports/robot
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "csfa/geometry/tangent_frame.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/metrics/coverage.h"
#include "csfa/raycast/embree_scene.h"
#include "csfa/robot/collision_model.h"
#include "csfa/robot/robot_setup.h"
#include "csfa/scan/simulated_scan.h"
#include "csfa/sensor/sensor_model.h"
#include "robot_rows.h"

namespace {

struct Search {
  double maxTiltDeg = 60.0, tiltStepDeg = 5.0;
  int directions = 24;
  std::vector<double> standoffs{30.0, 27.0, 33.0};
  std::vector<double> clearances{0.5, 5.0, 10.0};  // ascending; the last is the avoidance's margin
};

struct Row {
  std::string piece;
  Eigen::Vector3d base;
  std::string error;
  std::size_t samples = 0;             // non-rim ground-truth samples
  double coverage = 0.0;               // the avoiding scan's
  std::size_t uncovered = 0;           // non-rim samples it leaves uncovered
  std::vector<std::size_t> reachable;  // per Search::clearances: of those, a measuring pose clear by it
  double seconds = 0.0;
  struct Sample {
    Eigen::Vector3d point;
    double clearance = 0.0;  // the best measuring pose's (0: none reads it, or none is clear); the search
                             // stops at the first one clear by the largest clearance
    double tiltDeg = 0.0;    // that pose's tilt from the face normal
    int side = 0;            // 0: the face normal's side, 1: the other
  };
  std::vector<Sample> uncoveredSamples;  // the uncovered samples, in the sampling's order
};

// The best clearance of a measuring configuration at `pose` (0 when none is clear or none exists); stops
// once one reaches `enough`.
double bestClearance(const csfa::ArmObstacle& obstacle, const csfa::Ur10e& robot, const csfa::ArmGeometry& g,
                     double toolOffset, const csfa::SensorPose& pose, double enough) {
  const csfa::Capsule head{pose.origin - toolOffset * pose.axis, pose.origin, g.headRadius, true};
  if (obstacle.clearance(head, g) < g.contactTolerance) return 0.0;  // no configuration can help
  double best = 0.0;
  for (const csfa::JointVector& q : robot.solveAxis(pose.origin, pose.axis, csfa::JointVector::Zero())) {
    best = std::max(best, obstacle.clearance(robot, q, g));
    if (best >= enough) break;
  }
  return best;
}

void runRow(Row& r, const Search& s, double step, double motionLimit) {
  const auto t0 = std::chrono::steady_clock::now();
  const csfa::TriangleMesh mesh = csfa::meshes::makePiece(r.piece);
  const csfa::SimulatedScanOptions o = csfa::experiments::robotRowOptions(
      csfa::meshes::pieceInfo(r.piece), r.base, csfa::experiments::RobotPolicy::Avoid, step, motionLimit);
  const csfa::SimulatedScan scan = csfa::simulateScan(mesh, o);
  r.coverage = scan.coverage.coverage;

  csfa::CoverageOptions co = o.coverage;
  co.step = step;
  co.rimBand = o.sensor.beams.beamRadius;
  const csfa::GroundTruth truth = csfa::makeGroundTruth(mesh, co);
  const std::vector<double> near = csfa::nearestDistances(scan.scan.points, truth.samples);

  const csfa::EmbreeScene scene(mesh);
  const std::unique_ptr<csfa::Sensor> sensor = csfa::makeSensor(scene, o.sensor);
  const csfa::ArmObstacle obstacle = csfa::ArmObstacle::fromMesh(mesh);
  const csfa::Ur10e robot(csfa::ur10eOptions(o.robot));
  const csfa::ArmGeometry& g = o.robot.geometry;
  const double toolOffset = o.robot.toolOffset;
  const double enough = s.clearances.back();
  r.reachable.assign(s.clearances.size(), 0);

  for (std::size_t i = 0; i < truth.samples.size(); ++i) {
    if (truth.rim[i]) continue;
    ++r.samples;
    if (near[i] <= step) continue;
    ++r.uncovered;
    const Eigen::Vector3d p = truth.samples[i];
    const Eigen::Vector3d faceN = csfa::closestPoint(mesh, p).normal;
    double best = 0.0, bestTilt = 0.0;
    int bestSide = 0;
    for (int side = 0; side < 2 && best < enough; ++side) {
      const Eigen::Vector3d n = side == 0 ? faceN : Eigen::Vector3d(-faceN);
      const csfa::TangentFrame f = csfa::tangentFrame(n);
      for (double tilt = 0.0; tilt <= s.maxTiltDeg + 1e-9 && best < enough; tilt += s.tiltStepDeg) {
        const double a = tilt * std::numbers::pi / 180.0;
        const int dirs = tilt == 0.0 ? 1 : s.directions;
        for (int k = 0; k < dirs && best < enough; ++k) {
          const double phi = 2.0 * std::numbers::pi * k / dirs;
          const Eigen::Vector3d u =
              (std::cos(a) * n + std::sin(a) * (std::cos(phi) * f.x + std::sin(phi) * f.y)).normalized();
          for (double standoff : s.standoffs) {
            const csfa::SensorPose pose{p + standoff * u, -u, 0.0};
            const std::optional<csfa::Measurement> m = sensor->measure(pose);
            if (!m || (m->point - p).norm() > step) continue;
            const double c = bestClearance(obstacle, robot, g, toolOffset, pose, enough);
            if (c > best) {
              best = c;
              bestTilt = tilt;
              bestSide = side;
            }
            if (best >= enough) break;
          }
        }
      }
    }
    for (std::size_t c = 0; c < s.clearances.size(); ++c)
      if (best >= s.clearances[c]) ++r.reachable[c];
    r.uncoveredSamples.push_back({p, best, best > 0.0 ? bestTilt : 0.0, best > 0.0 ? bestSide : 0});
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

using csfa::experiments::baseName;

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

void writeTables(const std::vector<Row>& rows, const Search& s, const std::filesystem::path& dir) {
  std::ofstream csv(dir / "reach.csv"), md(dir / "reach.md");
  csv << "piece,base_mm,samples,coverage,uncovered";
  for (double c : s.clearances) csv << ",reachable_" << number(c) << "mm";
  for (double c : s.clearances) csv << ",coverage_bound_" << number(c) << "mm";
  csv << ",no_clear_pose,wall_s\n";
  std::string list;
  for (double c : s.clearances) list += (list.empty() ? "" : " / ") + number(c);
  md << "| piece | base mm | samples | avoiding coverage | uncovered | of which reachable, clearance " << list
     << " mm | coverage bound, clearance " << list << " mm | no clear pose | wall s |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    if (!r.error.empty()) {
      csv << r.piece << ',' << baseName(r.base) << ",error: " << r.error << '\n';
      md << "| " << r.piece << " | " << baseName(r.base) << " | error: " << r.error << " |||||||\n";
      continue;
    }
    const double n = static_cast<double>(std::max<std::size_t>(r.samples, 1));
    const double covered = static_cast<double>(r.samples - r.uncovered);
    const double none = static_cast<double>(r.uncovered - r.reachable.front()) / n;
    char f[64];
    csv << r.piece << ',' << baseName(r.base) << ',' << r.samples;
    std::snprintf(f, sizeof f, ",%.4f,%zu", r.coverage, r.uncovered);
    csv << f;
    std::string reach, bound;
    for (std::size_t k : r.reachable) {
      csv << ',' << k;
      reach += (reach.empty() ? "" : " / ") + std::to_string(k);
    }
    for (std::size_t k : r.reachable) {
      const double b = (covered + static_cast<double>(k)) / n;
      std::snprintf(f, sizeof f, ",%.4f", b);
      csv << f;
      std::snprintf(f, sizeof f, "%.2f%%", 100.0 * b);
      bound += (bound.empty() ? "" : " / ") + std::string(f);
    }
    std::snprintf(f, sizeof f, ",%.4f,%.1f\n", none, r.seconds);
    csv << f;
    std::snprintf(f, sizeof f, "%.2f%%", 100.0 * r.coverage);
    md << "| " << r.piece << " | " << baseName(r.base) << " | " << r.samples << " | " << f << " | "
       << r.uncovered << " | " << reach << " | " << bound << " | ";
    std::snprintf(f, sizeof f, "%.2f%% | %.0f |\n", 100.0 * none, r.seconds);
    md << f;
  }
}

// reach_samples.csv: every uncovered sample of every row, with its best measuring pose.
void writeSamples(const std::vector<Row>& rows, const std::filesystem::path& dir) {
  std::ofstream csv(dir / "reach_samples.csv");
  csv << "piece,base_mm,x_mm,y_mm,z_mm,best_clearance_mm,tilt_deg,side\n";
  char f[160];
  for (const Row& r : rows)
    for (const Row::Sample& u : r.uncoveredSamples) {
      std::snprintf(f, sizeof f, ",%.3f,%.3f,%.3f,%.2f,%g,%d\n", u.point.x(), u.point.y(), u.point.z(),
                    u.clearance, u.tiltDeg, u.side);
      csv << r.piece << ',' << baseName(r.base) << f;
    }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"What a collision-free UR10e could measure at all, against the avoiding scan's coverage"};
  std::string out = "notebooks-exports/robot";
  double step = 6.0, motionLimit = 0.5;
  int threads = 0;
  std::vector<std::string> only;
  Search search;
  bool samples = false;
  app.add_option("--out", out, "Output folder for reach.csv and reach.md");
  app.add_flag("--samples", samples,
               "Also write reach_samples.csv: every uncovered sample, the best clearance of a measuring "
               "pose for it, that pose's tilt and side");
  app.add_option("--step", step, "Step d, mm (default 6, as the robot study)");
  app.add_option("--motion-limit", motionLimit, "The avoiding scan's --motion-limit, rad");
  app.add_option("--threads", threads, "Rows in parallel (0: all cores)");
  app.add_option("--pieces", only, "Only these pieces")->delimiter(',');
  app.add_option("--max-tilt", search.maxTiltDeg,
                 "Largest tilt of the sensor axis from the normal searched, deg")
      ->check(CLI::Range(0.0, 80.0));
  app.add_option("--tilt-step", search.tiltStepDeg, "Tilt step of the search, deg")
      ->check(CLI::Range(0.5, 80.0));
  app.add_option("--directions", search.directions, "Tilt directions round the normal")
      ->check(CLI::Range(1, 360));
  app.add_option("--clearances", search.clearances,
                 "Clearances counted, mm, ascending (default 0.5,5,10: the contact tolerance, half the "
                 "avoidance's margin, the margin)")
      ->delimiter(',')
      ->check(CLI::Range(0.5, 100.0));
  CLI11_PARSE(app, argc, argv);
  if (search.clearances.empty() || !std::is_sorted(search.clearances.begin(), search.clearances.end())) {
    std::cerr << "reach_study: --clearances: give one or more clearances in ascending order\n";
    return 2;
  }
  if (!csfa::experiments::knownPieces(only, "reach_study")) return 2;
  const std::vector<Eigen::Vector3d> bases = csfa::experiments::robotBases();
  std::vector<Row> rows;
  for (const csfa::meshes::PieceInfo& p : csfa::meshes::pieces()) {
    if (!only.empty() && std::find(only.begin(), only.end(), p.name) == only.end()) continue;
    for (const Eigen::Vector3d& b : bases) {
      Row r;
      r.piece = p.name;
      r.base = b;
      rows.push_back(r);
    }
  }
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  const auto t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(std::size_t{0}, rows.size(), [&](std::size_t i) {
    try {
      runRow(rows[i], search, step, motionLimit);
    } catch (const std::exception& e) {
      rows[i].error = e.what();
    }
  });
  std::filesystem::create_directories(out);
  writeTables(rows, search, out);
  if (samples) writeSamples(rows, out);
  std::cerr << "reach_study: " << rows.size() << " rows in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s -> " << out
            << '\n';
  return 0;
}
