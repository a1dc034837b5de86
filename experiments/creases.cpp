// Parts with creases and fillets, with no curvature input (planner/csfa.h, "Crease retries").
// Scans every built-in test piece, the smooth ones of the paper and the creased ones (l_bracket,
// filleted_box, stiffened_panel, creases), in four modes at d = 3 mm with the tri-laser:
//   online            `csfa scan --online --crease-retry on`: proximity memory, crease retries
//   online-noretry    the same with --crease-retry off (the default): the online mode without retries
//   auto-leaf         `--auto-leaf`: Eq. (3) leaf from the mesh's robust curvature (no retries)
//   eq3               `--kappa <the piece's kappaMax>`: Eq. (3) leaf from the analytic curvature of
//                     the faces and fillets (a sharp crease has none; no retries)
// and tabulates coverage, raster coverage, over-sampling, largest gap, points, probes and retries (all
// retries, those that read a point, and readings whose normal turned past 30 degrees).
// Inputs: none (generated pieces). Outputs in --out (default notebooks-exports/creases): creases.csv
// (one row per piece and mode) and creases.md (the same as a table). A mode a piece rejects (Eq. (3)
// with a curvature too large for the step) is a row with its one-line error.
// Command (from the repository root, a few minutes on 2 cores):
//   nice build/experiments/creases --out notebooks-exports/creases
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"

namespace {

struct Row {
  std::string piece, mode, error;
  csfa::CoverageReport coverage;
  std::size_t probes = 0, retries = 0, retriesWithData = 0, sharpTurns = 0;
};

Row scan(const csfa::TriangleMesh& mesh, const std::string& piece, const std::string& mode) {
  csfa::SimulatedScanOptions o;
  o.step = 3.0;
  if (mode == "online" || mode == "online-noretry") o.online = true;
  if (mode == "online") o.creaseRetry = "on";
  if (mode == "online-noretry") o.creaseRetry = "off";
  if (mode == "auto-leaf") o.autoLeaf = true;
  if (mode == "eq3") o.kappa = csfa::meshes::pieceInfo(piece).kappaMax;
  Row row{piece, mode, "", {}};
  try {
    const csfa::SimulatedScan s = csfa::simulateScan(mesh, o);
    row.coverage = s.coverage;
    row.probes = s.scan.probeCount();
    row.retries = s.scan.retries.size();
    for (const auto& r : s.scan.retries)
      row.retriesWithData += s.scan.probe(r.probe).outcome == csfa::ProbeOutcome::Surface ? 1 : 0;
    row.sharpTurns = s.scan.sharpTurns;
  } catch (const csfa::Error& e) {
    row.error = e.what();
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Coverage of creased and smooth pieces: online with and without crease retries, auto-leaf, Eq. 3"};
  std::string out = "notebooks-exports/creases";
  app.add_option("--out", out, "Output folder");
  CLI11_PARSE(app, argc, argv);
  std::filesystem::create_directories(out);
  const std::vector<std::string> modes = {"online", "online-noretry", "auto-leaf", "eq3"};
  std::vector<Row> rows;
  for (const auto& info : csfa::meshes::pieces()) {
    const csfa::TriangleMesh mesh = csfa::meshes::makePiece(info.name);
    for (const auto& mode : modes) {
      std::cerr << "creases: " << info.name << " " << mode << "\n";
      rows.push_back(scan(mesh, info.name, mode));
    }
  }
  std::ofstream csv(out + "/creases.csv");
  csv << "piece,mode,coverage,coverage_raster,over_sampling,largest_gap_mm,points,probes,retries,"
         "retries_with_data,sharp_turns,error\n";
  std::ofstream md(out + "/creases.md");
  md << "# Creases: coverage by piece and mode (d = 3 mm, tri-laser)\n\n"
     << "Made by `experiments/creases.cpp` (its header has the modes and the command). Coverage: ground-"
        "truth samples within d of a point (rim band excluded); raster: within d/sqrt(2); over-sampling: "
        "points d^2 / area.\n\n"
     << "| piece | mode | coverage % | raster % | over-sampling | largest gap mm | points | probes | "
        "retries | with data | sharp turns |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (const Row& r : rows) {
    if (!r.error.empty()) {
      csv << r.piece << "," << r.mode << ",,,,,,,,,,\"" << r.error << "\"\n";
      md << "| " << r.piece << " | " << r.mode << " | " << r.error << " ||||||||\n";
      continue;
    }
    const csfa::CoverageReport& c = r.coverage;
    std::snprintf(line, sizeof line, "%s,%s,%.6f,%.6f,%.4f,%.3f,%zu,%zu,%zu,%zu,%zu,\n", r.piece.c_str(),
                  r.mode.c_str(), c.coverage, c.rasterCoverage, c.overSampling, c.largestGap, c.points,
                  r.probes, r.retries, r.retriesWithData, r.sharpTurns);
    csv << line;
    std::snprintf(line, sizeof line,
                  "| %s | %s | %.2f | %.2f | %.3f | %.2f | %zu | %zu | %zu | %zu | %zu |\n", r.piece.c_str(),
                  r.mode.c_str(), 100 * c.coverage, 100 * c.rasterCoverage, c.overSampling, c.largestGap,
                  c.points, r.probes, r.retries, r.retriesWithData, r.sharpTurns);
    md << line;
  }
  std::cerr << "creases: wrote " << out << "/creases.csv and creases.md\n";
  return 0;
}
