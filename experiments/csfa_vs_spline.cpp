// CSFA against the spline-surface baseline the paper's introduction names (its refs. [7-9], [11]):
// the same simulated tri-laser (default beams, 0.01 mm noise, seed 1), the same parts, the same metrics.
//
// What it does: for every built-in test piece at step d (default 3 mm) it runs four scans from the
// default start (the vertex nearest the box centre): CSFA --online, CSFA with the Eq. (3) leaf from the
// piece's analytic kappa (csfa::meshes::pieceInfo), and the spline baseline (planner/spline_planner.h)
// in its height and parametric forms over the default domain (the workspace's footprint in the start's
// tangent plane). No robot: the scan time column is the simulator's wall time, not a robot's.
//
// Inputs: none. Outputs, in --out (default notebooks-exports/csfa-vs-spline):
//   table.csv, table.md  one row per (piece, planner): coverage, raster coverage (d / sqrt 2), largest
//                        gap mm, over-sampling, probes, no-data probes, path length mm, rearrangements,
//                        point error p99 mm, normal error p99 deg, wall seconds
// Scans run in parallel (TBB); each is deterministic, so the table equals a serial run's (--threads 1)
// apart from the seconds column.
//
// Command (from the build folder; several minutes on two cores):
//   ./experiments/csfa_vs_spline --out ../notebooks-exports/csfa-vs-spline
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"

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
  std::string piece, planner, error;
  csfa::SimulatedScan scan;
};

void writeTables(const std::vector<Row>& rows, const std::filesystem::path& dir) {
  std::ofstream csv(dir / "table.csv"), md(dir / "table.md");
  csv << "piece,planner,coverage,raster_coverage,largest_gap_mm,over_sampling,probes,no_data_probes,path_"
         "length_mm,"
         "rearrangements,point_error_p99_mm,normal_error_p99_deg,seconds\n";
  md << "| piece | planner | coverage | raster cov. | gap mm | over-samp. | probes | no-data | path m | "
        "rearr. | "
        "pt err p99 mm | n err p99 deg | s |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    if (!r.error.empty()) {
      csv << r.piece << ',' << r.planner << ",error: " << r.error << '\n';
      md << "| " << r.piece << " | " << r.planner << " | error: " << r.error << " |||||||||||\n";
      continue;
    }
    const csfa::SimulatedScan& s = r.scan;
    const double pe = s.accuracy ? s.accuracy->pointErrorMm.p99 : 0.0;
    const double ne = s.accuracy ? s.accuracy->normalErrorDeg.p99 : 0.0;
    char line[512];
    std::snprintf(line, sizeof line, "%s,%s,%.4f,%.4f,%.2f,%.3f,%zu,%zu,%.0f,%zu,%.4f,%.3f,%.1f",
                  r.piece.c_str(), r.planner.c_str(), s.coverage.coverage, s.coverage.rasterCoverage,
                  s.coverage.largestGap, s.coverage.overSampling, s.path.probes, s.path.boundaryProbes,
                  s.path.pathLength, s.path.rearrangements, pe, ne, s.scanSeconds + s.evalSeconds);
    csv << line << '\n';
    std::snprintf(line, sizeof line,
                  "| %s | %s | %.1f%% | %.1f%% | %.1f | %.2f | %zu | %zu | %.1f | %zu | %.3f | %.2f | %.0f |",
                  r.piece.c_str(), r.planner.c_str(), 100 * s.coverage.coverage,
                  100 * s.coverage.rasterCoverage, s.coverage.largestGap, s.coverage.overSampling,
                  s.path.probes, s.path.boundaryProbes, s.path.pathLength / 1000.0, s.path.rearrangements, pe,
                  ne, s.scanSeconds + s.evalSeconds);
    md << line << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"CSFA against the global spline-surface raster baseline on every test piece"};
  std::string out = "notebooks-exports/csfa-vs-spline";
  double step = 3.0;
  int threads = 0;
  std::vector<std::string> only;
  app.add_option("--out", out, "Output folder");
  app.add_option("--step", step, "Step d, mm");
  app.add_option("--threads", threads, "Worker threads (0: all cores)");
  app.add_option("--pieces", only, "Pieces to run (default: all)")->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  std::vector<Row> rows;
  for (const csfa::meshes::PieceInfo& p : csfa::meshes::pieces())
    if (only.empty() || std::find(only.begin(), only.end(), p.name) != only.end())
      for (const char* name : kPlanners) rows.push_back({p.name, name, "", {}});
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads > 0 ? threads : 1 << 16);
  tbb::parallel_for(std::size_t{0}, rows.size(), [&](std::size_t i) {
    Row& r = rows[i];
    try {
      r.scan = csfa::simulateScan(csfa::meshes::makePiece(r.piece),
                                  optionsFor(r.piece, static_cast<int>(i % 4), step));
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    std::cerr << "csfa_vs_spline: " << r.piece << " " << r.planner << " done\n";
  });
  std::filesystem::create_directories(out);
  writeTables(rows, out);
  std::cout << "csfa_vs_spline: wrote " << (std::filesystem::path(out) / "table.md").string() << "\n";
  return 0;
}
