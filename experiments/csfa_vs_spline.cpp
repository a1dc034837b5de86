// CSFA against the spline-surface baseline the paper's introduction names (its refs. [7-9], [11]):
// the same simulated tri-laser (default beams, 0.01 mm noise, seed 1), the same parts, the same metrics,
// the same UR10e.
//
// What it does: for every built-in test piece and every step d in --steps (default 3 and 6 mm) it runs
// four planners from the default start (the vertex nearest the box centre): CSFA --online, CSFA with
// the Eq. (3) leaf from the piece's analytic kappa (csfa::meshes::pieceInfo), and the spline baseline
// (planner/spline_planner.h) in its height and parametric forms over the default domain (the
// workspace's footprint in the start's tangent plane). Each cell is scanned twice: without a robot for
// the geometric metrics, and with the UR10e at --base (default (-650, 0, -300) mm, the placement of the
// tests and of experiments/path_order) for the robot's scan time and the targets it cannot reach.
//
// Inputs: none. Outputs, in --out (default notebooks-exports/csfa-vs-spline):
//   table.csv, table.md  one row per (piece, d, planner): coverage, raster coverage (d / sqrt 2), largest
//                        gap mm, over-sampling, probes, no-data probes, path length mm, rearrangements,
//                        point error mean and p99 mm, normal error mean and p99 deg, robot scan time s,
//                        unreachable targets, simulator wall seconds
//   with --dump DIR      DIR/<piece>_d<d>_<planner>_points.csv (x,y,z of every point found) and
//                        _probes.csv (x,y,z,surface of every probe target, in probe order), for
//                        scripts/plot_csfa_vs_spline.py
// Scans run in parallel (TBB); each is deterministic, so the table equals a serial run's (--threads 1)
// apart from the seconds column.
//
// Command (from the build folder; about five minutes on two shared cores):
//   ./experiments/csfa_vs_spline --threads 2 --dump /tmp/csfa-vs-spline --out
//   ../notebooks-exports/csfa-vs-spline
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"
#include "known_pieces.h"

namespace {

const char* const kPlanners[] = {"csfa-online", "csfa-eq3", "spline-height", "spline-parametric"};

csfa::SimulatedScanOptions optionsFor(const std::string& piece, int planner, double step) {
  csfa::SimulatedScanOptions o;
  o.step = step;
  if (planner == 0) o.online = true;
  if (planner == 1) o.kappa = csfa::meshes::pieceInfo(piece).kappaMax;
  if (planner >= 2) {
    o.planner = csfa::PlannerKind::Spline;
    o.splineForm = planner == 2 ? csfa::SplineForm::Height : csfa::SplineForm::Parametric;
  }
  return o;
}

struct Row {
  std::string piece;
  double step = 0.0;
  int planner = 0;
  std::string error, robotError;  // written by different tasks
  csfa::SimulatedScan scan;
  double robotSeconds = -1.0;  // -1: no robot run
  std::size_t unreachable = 0;
};

std::string stepName(double step) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", step);
  return b;
}

void writeTables(const std::vector<Row>& rows, const std::filesystem::path& dir) {
  std::ofstream csv(dir / "table.csv"), md(dir / "table.md");
  csv << "piece,step_mm,planner,coverage,raster_coverage,largest_gap_mm,over_sampling,probes,no_data_probes,"
         "path_length_mm,rearrangements,point_error_mean_mm,point_error_p99_mm,normal_error_mean_deg,"
         "normal_error_p99_deg,robot_scan_time_s,robot_unreachable,seconds\n";
  md << "| piece | d | planner | coverage | raster cov. | gap mm | over-samp. | probes | no-data | path m | "
        "rearr. | pt err mean / p99 mm | n err mean / p99 deg | robot s | unreach. | sim s |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const char* planner = kPlanners[r.planner];
    if (!r.error.empty()) {
      csv << r.piece << ',' << stepName(r.step) << ',' << planner << ",error: " << r.error << '\n';
      md << "| " << r.piece << " | " << stepName(r.step) << " | " << planner << " | error: " << r.error
         << " |||||||||||||\n";
      continue;
    }
    const csfa::SimulatedScan& s = r.scan;
    const csfa::ErrorStats pe = s.accuracy ? s.accuracy->pointErrorMm : csfa::ErrorStats{};
    const csfa::ErrorStats ne = s.accuracy ? s.accuracy->normalErrorDeg : csfa::ErrorStats{};
    char line[768];
    std::snprintf(line, sizeof line,
                  "%s,%s,%s,%.4f,%.4f,%.2f,%.3f,%zu,%zu,%.0f,%zu,%.4f,%.4f,%.3f,%.3f,%.1f,%zu,%.1f",
                  r.piece.c_str(), stepName(r.step).c_str(), planner, s.coverage.coverage,
                  s.coverage.rasterCoverage, s.coverage.largestGap, s.coverage.overSampling, s.path.probes,
                  s.path.boundaryProbes, s.path.pathLength, s.path.rearrangements, pe.mean, pe.p99, ne.mean,
                  ne.p99, r.robotSeconds, r.unreachable, s.scanSeconds + s.evalSeconds);
    csv << line << '\n';
    std::snprintf(
        line, sizeof line,
        "| %s | %s | %s | %.1f%% | %.1f%% | %.1f | %.2f | %zu | %zu | %.1f | %zu | %.3f / %.3f | %.2f / "
        "%.2f | %s | %zu | %.0f |",
        r.piece.c_str(), stepName(r.step).c_str(), planner, 100 * s.coverage.coverage,
        100 * s.coverage.rasterCoverage, s.coverage.largestGap, s.coverage.overSampling, s.path.probes,
        s.path.boundaryProbes, s.path.pathLength / 1000.0, s.path.rearrangements, pe.mean, pe.p99, ne.mean,
        ne.p99, r.robotSeconds < 0 ? "-" : std::to_string(static_cast<long>(r.robotSeconds + 0.5)).c_str(),
        r.unreachable, s.scanSeconds + s.evalSeconds);
    md << line << '\n';
  }
}

void dump(const Row& r, const std::filesystem::path& dir) {
  const std::string stem = r.piece + "_d" + stepName(r.step) + "_" + kPlanners[r.planner];
  std::ofstream points(dir / (stem + "_points.csv")), probes(dir / (stem + "_probes.csv"));
  points << "x,y,z\n";
  char line[160];
  for (const Eigen::Vector3d& p : r.scan.scan.points) {
    std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f\n", p.x(), p.y(), p.z());
    points << line;
  }
  probes << "x,y,z,surface\n";
  for (const csfa::ProbeRecord& p : r.scan.scan.probeRecords()) {
    std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,%d\n", p.target.x(), p.target.y(), p.target.z(),
                  p.outcome == csfa::ProbeOutcome::Surface ? 1 : 0);
    probes << line;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"CSFA against the global spline-surface raster baseline on every test piece"};
  std::string out = "notebooks-exports/csfa-vs-spline", dumpDir;
  std::vector<double> steps{3.0, 6.0};
  std::vector<double> base{-650.0, 0.0, -300.0};
  bool noRobot = false;
  int threads = 0;
  std::vector<std::string> only;
  app.add_option("--out", out, "Output folder");
  app.add_option("--steps", steps, "Steps d, mm")->delimiter(',')->check(CLI::PositiveNumber);
  app.add_option("--base", base, "UR10e base X,Y,Z in world, mm")->delimiter(',')->expected(3);
  app.add_flag("--no-robot", noRobot, "Skip the robot runs (no scan time column)");
  app.add_option("--threads", threads, "Worker threads (0: all cores)");
  app.add_option("--pieces", only, "Pieces to run (default: all)")->delimiter(',');
  app.add_option("--dump", dumpDir,
                 "Also write every scan's points and probe targets here (for the figures)");
  CLI11_PARSE(app, argc, argv);
  if (!csfa::experiments::knownPieces(only, "csfa_vs_spline")) return 2;
  std::vector<Row> rows;
  for (const csfa::meshes::PieceInfo& p : csfa::meshes::pieces())
    if (only.empty() || std::find(only.begin(), only.end(), p.name) != only.end())
      for (const double step : steps)
        for (int k = 0; k < 4; ++k) {
          Row r;
          r.piece = p.name, r.step = step, r.planner = k;
          rows.push_back(std::move(r));
        }
  if (!dumpDir.empty()) std::filesystem::create_directories(dumpDir);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads > 0 ? threads : 1 << 16);
  // Twice the cells: even tasks are the metric scans, odd ones the robot's.
  tbb::parallel_for(std::size_t{0}, 2 * rows.size(), [&](std::size_t t) {
    Row& r = rows[t / 2];
    const bool robot = t % 2 == 1;
    if (robot && noRobot) return;
    try {
      const csfa::TriangleMesh mesh = csfa::meshes::makePiece(r.piece);
      csfa::SimulatedScanOptions o = optionsFor(r.piece, r.planner, r.step);
      if (robot) {
        o.robot.model = "ur10e";
        o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(base[0], base[1], base[2]));
        o.robot.motionLimit = 0.0;  // none: the planners compared without the push-back policy
        o.evaluate = false;
        const csfa::SimulatedScan s = csfa::simulateScan(mesh, o);
        r.robotSeconds = s.robot ? s.robot->totalSeconds() : -1.0;
        r.unreachable = s.robot ? s.robot->unreachable.size() : 0;
      } else {
        r.scan = csfa::simulateScan(mesh, o);
        if (!dumpDir.empty()) dump(r, dumpDir);
      }
    } catch (const std::exception& e) {
      (robot ? r.robotError : r.error) = e.what();
    }
    std::cerr << "csfa_vs_spline: " << r.piece << " d " << r.step << " " << kPlanners[r.planner]
              << (robot ? " robot" : "") << " done\n";
  });
  for (Row& r : rows)
    if (r.error.empty() && !r.robotError.empty()) r.error = "robot: " + r.robotError;
  std::filesystem::create_directories(out);
  writeTables(rows, out);
  std::cout << "csfa_vs_spline: wrote " << (std::filesystem::path(out) / "table.md").string() << "\n";
  return 0;
}
