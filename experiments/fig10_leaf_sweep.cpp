// Fig. 10 of Poole et al. 2021: a leaf width that is too large for the surface's curvature makes CSFA
// stop early (aliasing), and Eq. (3) is the width at which that stops happening.
//
// What it does: for each piece (default: the bowl R 150 mm seen from inside, as in the paper's Fig. 10;
// the sphere R 150 mm seen from outside; the saddle z = (x^2 - y^2) / 300, negative Gaussian curvature,
// which the paper never tested) it runs one simulated scan (csfa/scan/simulated_scan.h, consuming alias
// rule, tri-laser with the default 5 mm beam radius and 0.01 mm noise, seed 1) per leaf width w, from
// w = 2 d down past the Eq. (3) width w3 = d (1 - kappa d / 2) / sqrt(3) in fine steps near w3, with
// d = 1 mm and kappa = 1 / 150 mm (the pieces' analytic maximum principal curvature).
// It reports where coverage first becomes complete (>= 99.5% of the ground-truth samples away from the
// rims within d of a discovered point) as w decreases, relative to w3.
//
// Inputs: none (the pieces are generated). Outputs, in --out (default experiments-out/fig10):
//   leaf_sweep.csv  one row per (piece, w): piece, w/d, w mm, coverage, largest gap mm, points,
//                   over-sampling (points d^2 / area), aliased hypotheses, probes, boundary probes
//   summary.csv     per piece: kappa, w3/d, the largest w/d from which every smaller w is complete,
//                   its ratio to w3, the next wider w/d of the sweep (the first incomplete one), and
//                   coverage and over-sampling at w3
//   <piece>_w<w/d>.ply  discovered clouds of the widest and narrowest w and of w3 (MeshLab)
// Scans run in parallel over leaf widths (TBB); each scan is deterministic and independent, so the
// tables are identical to a serial run (--threads 1).
//
// Command (from the build folder, about 2 minutes of two otherwise idle cores; 10.4 M probes):
//   ./experiments/fig10_leaf_sweep --out ../experiments-out/fig10
// The same with a step where the curvature term of Eq. (3) matters more (kappa d = 0.067; 15 s):
//   ./experiments/fig10_leaf_sweep --step 10 --out ../experiments-out/fig10_d10
//       --ratios 1.3,1.2,1.15,1.1,1.05,1.0,0.95,0.9,0.85,0.8,0.75,0.7,0.65,0.6,0.55,0.5   (one line)
// Other sweeps: --pieces bowl --ratios 1.0,0.9,0.8; --threads 1 gives the same files, serially.
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "csfa/io/scan_files.h"
#include "csfa/mesh/sample.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/metrics/coverage.h"
#include "csfa/planner/leaf_width.h"
#include "csfa/scan/simulated_scan.h"

namespace {

struct Row {
  std::string piece;
  double ratio = 0.0;  // w / d
  bool eq3 = false;    // the Eq. (3) width itself
  csfa::SimulatedScan scan;
};

// Default sweep of w / d: coarse from 2 to 1.2, steps of 0.05 from 1.15 to 0.9 (where the premature stop
// sets in), then 0.8, 0.7, 0.6 and 0.55, past w3 = 0.5754 (d = 1 mm, kappa = 1/150); w3 itself is added
// per piece. Narrow leaves cost most (points grow like 1/w^2), so the sweep stops at 0.55.
std::vector<double> defaultRatios() {
  std::vector<double> r = {2.0, 1.6, 1.3, 1.2};
  for (int i = 115; i >= 90; i -= 5) r.push_back(i / 100.0);
  for (const double x : {0.8, 0.7, 0.6, 0.55}) r.push_back(x);
  return r;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Fig. 10 leaf-width sweep: coverage vs octree leaf width on the bowl, sphere and saddle"};
  std::string out = "experiments-out/fig10";
  std::vector<std::string> pieces = {"bowl", "sphere", "saddle"};
  std::vector<double> ratios;
  double step = 1.0;
  int threads = 2;
  app.add_option("--out", out, "Output folder")->default_val(out);
  app.add_option("--pieces", pieces, "Test pieces")->delimiter(',');
  app.add_option("--ratios", ratios, "Leaf widths as w/d (default: 2 .. 0.5, fine near Eq. 3)")
      ->delimiter(',');
  app.add_option("--step", step, "Step d, mm")->default_val(1.0);
  app.add_option("--threads", threads, "Scans in parallel")->default_val(2);
  CLI11_PARSE(app, argc, argv);
  if (ratios.empty()) ratios = defaultRatios();
  if (threads < 1 || !(step > 0.0)) {
    std::cerr << "fig10_leaf_sweep: --threads must be >= 1 and --step > 0\n";
    return 2;
  }

  try {
    std::filesystem::create_directories(out);
    std::vector<csfa::TriangleMesh> meshes;
    // The ground truth is drawn once per piece (csfa/metrics/coverage.h makeGroundTruth): sampling
    // 0.6-1.1 M points and their rim distances costs more than a scan with a wide leaf.
    std::vector<csfa::GroundTruth> truths;
    std::vector<Row> rows;
    const csfa::SimulatedScanOptions defaults;
    for (std::size_t p = 0; p < pieces.size(); ++p) {
      meshes.push_back(csfa::meshes::makePiece(pieces[p]));
      csfa::CoverageOptions truthOptions;
      truthOptions.step = step;
      truthOptions.rimBand = defaults.sensor.beams.beamRadius;
      truths.push_back(csfa::makeGroundTruth(meshes.back(), truthOptions));
      const double kappa = csfa::meshes::pieceInfo(pieces[p]).kappaMax;
      const double w3 = csfa::leafWidthForCurvature(step, kappa) / step;
      std::vector<double> rs = ratios;
      rs.push_back(w3);
      std::sort(rs.begin(), rs.end(), std::greater<>());
      rs.erase(std::unique(rs.begin(), rs.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
               rs.end());
      for (const double r : rs) rows.push_back({pieces[p], r, std::abs(r - w3) < 1e-9, {}});
    }

    const auto t0 = std::chrono::steady_clock::now();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    tbb::parallel_for(std::size_t{0}, rows.size(), [&](std::size_t i) {
      Row& row = rows[i];
      const std::size_t p =
          static_cast<std::size_t>(std::find(pieces.begin(), pieces.end(), row.piece) - pieces.begin());
      csfa::SimulatedScanOptions o;
      o.step = step;
      o.leafWidth = row.ratio * step;
      o.evaluate = false;
      row.scan = csfa::simulateScan(meshes[p], o);
      const auto t1 = std::chrono::steady_clock::now();
      row.scan.coverage = csfa::evaluateCoverage(truths[p], row.scan.scan.points);
      row.scan.evalSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      std::fprintf(stderr, "fig10: %-7s w/d %.4f  coverage %7.3f%%  points %7zu  probes %7zu  %.1f s\n",
                   row.piece.c_str(), row.ratio, 100 * row.scan.coverage.coverage,
                   row.scan.scan.points.size(), row.scan.path.probes,
                   row.scan.scanSeconds + row.scan.evalSeconds);
    });
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::ostringstream table, summary;
    table << "piece,w_over_d,leaf_mm,coverage,largest_gap_mm,points,over_sampling,aliased,probes,boundary_"
             "probes,eq3\n";
    summary << "piece,kappa_per_mm,eq3_w_over_d,complete_from_w_over_d,complete_over_eq3,first_incomplete_w_"
               "over_d,"
               "coverage_at_eq3,over_sampling_at_eq3\n";
    for (std::size_t p = 0; p < pieces.size(); ++p) {
      std::vector<const Row*> mine;
      for (const Row& r : rows)
        if (r.piece == pieces[p]) mine.push_back(&r);  // widest first
      const double kappa = csfa::meshes::pieceInfo(pieces[p]).kappaMax;
      double completeFrom = std::nan(""), firstIncomplete = std::nan("");
      const Row* atEq3 = nullptr;
      // Walk from the narrowest leaf up: the largest w such that it and every smaller w is complete.
      for (auto it = mine.rbegin(); it != mine.rend(); ++it) {
        if ((*it)->scan.coverage.coverage < 0.995) {
          firstIncomplete = (*it)->ratio;
          break;
        }
        completeFrom = (*it)->ratio;
      }
      for (const Row* r : mine) {
        const auto& c = r->scan.coverage;
        table << r->piece << ',' << fixed(r->ratio, 4) << ',' << fixed(r->ratio * step, 4) << ','
              << fixed(c.coverage, 6) << ',' << fixed(c.largestGap, 3) << ',' << r->scan.scan.points.size()
              << ',' << fixed(c.overSampling, 4) << ',' << r->scan.scan.aliased << ',' << r->scan.path.probes
              << ',' << r->scan.path.boundaryProbes << ',' << (r->eq3 ? 1 : 0) << '\n';
        if (r->eq3) atEq3 = r;
      }
      const double w3 = csfa::leafWidthForCurvature(step, kappa) / step;
      summary << pieces[p] << ',' << fixed(kappa, 6) << ',' << fixed(w3, 4) << ','
              << (std::isnan(completeFrom) ? "none" : fixed(completeFrom, 4)) << ','
              << (std::isnan(completeFrom) ? "none" : fixed(completeFrom / w3, 4)) << ','
              << (std::isnan(firstIncomplete) ? "none" : fixed(firstIncomplete, 4)) << ','
              << fixed(atEq3->scan.coverage.coverage, 6) << ',' << fixed(atEq3->scan.coverage.overSampling, 4)
              << '\n';
      for (const Row* r : {mine.front(), mine.back(), atEq3}) {
        const std::string name = pieces[p] + "_w" + fixed(r->ratio, 4) + ".ply";
        csfa::writePointCloudPly(std::filesystem::path(out) / name, r->scan.scan.points,
                                 r->scan.scan.normals);
      }
    }
    csfa::writeText(std::filesystem::path(out) / "leaf_sweep.csv", table.str());
    csfa::writeText(std::filesystem::path(out) / "summary.csv", summary.str());
    std::cout << summary.str();
    std::fprintf(stderr, "fig10: %zu scans in %.1f s wall; tables in %s\n", rows.size(), wall, out.c_str());
  } catch (const std::exception& e) {
    std::cerr << "fig10_leaf_sweep: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
