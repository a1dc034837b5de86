// Parts with creases and fillets, with no curvature input (planner/csfa.h, "Crease retries").
// Scans every built-in test piece, the smooth ones of the paper and the creased ones (l_bracket,
// filleted_box, stiffened_panel, creases), in four modes at d = 3 mm with the tri-laser:
//   online            `csfa scan --online --crease-retry on`: proximity memory, crease retries
//   online-noretry    the same with --crease-retry off (the default): the online mode without retries
//   auto-leaf         `--auto-leaf`: Eq. (3) leaf from the mesh's robust curvature (no retries)
//   eq3               `--kappa <the piece's kappaMax>`: Eq. (3) leaf from the analytic curvature of
//                     the faces and fillets (a sharp crease has none; no retries)
// and tabulates coverage, raster coverage, over-sampling, largest gap, points, probes, retries (the
// ladders' retries and those that read a point), the fine steps along crease lines (`along`, and
// those that read a point), readings whose normal turned past 30 degrees, and the path (sensor-origin
// moves between probes over probes x d).
// Where the online mode misses: the uncovered ground-truth samples (outside the rim band) of each
// creased piece binned by their distance to the nearest crease line (mesh edges whose faces' normals
// differ by more than 30 degrees) and, for comparison, how many samples lie in each bin.
// Inputs: none (generated pieces). Outputs in --out (default notebooks-exports/creases): creases.csv
// (one row per piece and mode), creases.md (the same as a table, then the band table) and band.csv
// (piece, bin, samples, uncovered). A mode a piece rejects (Eq. (3) with a curvature too large for the
// step) is a row with its one-line error. --pieces restricts the pieces, --modes the modes (default
// all).
// Command (from the repository root, a few minutes on 2 cores):
//   nice build/experiments/creases --out notebooks-exports/creases
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/metrics/coverage.h"
#include "csfa/scan/simulated_scan.h"
#include "csfa/sensor/tri_laser.h"
#include "known_pieces.h"

namespace {

struct Row {
  std::string piece, mode, error;
  csfa::CoverageReport coverage;
  std::size_t probes = 0, retries = 0, retriesWithData = 0, along = 0, alongWithData = 0, sharpTurns = 0;
  double pathPerProbe = 0.0;  // path length / (probes x d)
  double pathLength = 0.0;    // mm
  std::vector<Eigen::Vector3d> points;
};

// Distance bins of the band table, mm: [0, 1), [1, 2), ..., [9, 10), [10, inf).
constexpr int kBins = 11;

// The mesh edges whose two faces' normals differ by more than 30 degrees, as segments.
std::vector<std::array<Eigen::Vector3d, 2>> creaseLines(const csfa::TriangleMesh& mesh) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> faces;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      std::uint32_t a = mesh.faces[f][k], b = mesh.faces[f][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      faces[{a, b}].push_back(f);
    }
  const double cos30 = std::cos(30.0 * 3.14159265358979323846 / 180.0);
  std::vector<std::array<Eigen::Vector3d, 2>> out;
  for (const auto& [edge, fs] : faces)
    if (fs.size() == 2 && csfa::faceNormal(mesh, fs[0]).dot(csfa::faceNormal(mesh, fs[1])) < cos30)
      out.push_back({mesh.vertices[edge.first], mesh.vertices[edge.second]});
  return out;
}

double distanceToSegments(const Eigen::Vector3d& q, const std::vector<std::array<Eigen::Vector3d, 2>>& segs) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : segs) {
    const Eigen::Vector3d ab = s[1] - s[0];
    const double t = std::clamp((q - s[0]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (q - s[0] - t * ab).norm());
  }
  return best;
}

// Per bin: samples outside the rim band, and of those the ones not within d of a point.
std::array<std::array<std::size_t, 2>, kBins> band(const csfa::TriangleMesh& mesh,
                                                   const std::vector<Eigen::Vector3d>& points, double d) {
  csfa::CoverageOptions c;
  c.step = d;
  c.rimBand = csfa::TriLaserOptions{}.beamRadius;
  const csfa::GroundTruth truth = csfa::makeGroundTruth(mesh, c);
  const std::vector<double> nearest = csfa::nearestDistances(points, truth.samples);
  const auto lines = creaseLines(mesh);
  std::array<std::array<std::size_t, 2>, kBins> out{};
  for (std::size_t i = 0; i < truth.samples.size(); ++i) {
    if (truth.rim[i]) continue;
    const double u = distanceToSegments(truth.samples[i], lines);
    const int bin = std::min(kBins - 1, static_cast<int>(u));
    ++out[bin][0];
    if (nearest[i] > d) ++out[bin][1];
  }
  return out;
}

Row scan(const csfa::TriangleMesh& mesh, const std::string& piece, const std::string& mode) {
  csfa::SimulatedScanOptions o;
  o.step = 3.0;
  if (mode == "online" || mode == "online-noretry") o.online = true;
  if (mode == "online") o.creaseRetry = "on";
  if (mode == "online-noretry") o.creaseRetry = "off";
  if (mode == "auto-leaf") o.autoLeaf = true;
  if (mode == "eq3") o.kappa = csfa::meshes::pieceInfo(piece).kappaMax;
  Row row;
  row.piece = piece;
  row.mode = mode;
  try {
    const csfa::SimulatedScan s = csfa::simulateScan(mesh, o);
    row.coverage = s.coverage;
    row.probes = s.scan.probeCount();
    for (const auto& r : s.scan.retries) {
      const bool data = s.scan.probe(r.probe).outcome == csfa::ProbeOutcome::Surface;
      const bool along = r.kind == csfa::RetryKind::Along;
      (along ? row.along : row.retries) += 1;
      (along ? row.alongWithData : row.retriesWithData) += data ? 1 : 0;
    }
    row.sharpTurns = s.scan.sharpTurns;
    row.pathLength = s.path.pathLength;
    row.pathPerProbe = s.path.probes > 0 ? s.path.pathLength / (double(s.path.probes) * o.step) : 0.0;
    row.points = s.scan.points;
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
  std::vector<std::string> only;
  const std::vector<std::string> all = {"online", "online-noretry", "auto-leaf", "eq3"};
  std::vector<std::string> modes = all;
  app.add_option("--out", out, "Output folder");
  app.add_option("--pieces", only, "Pieces to scan (default all)");
  app.add_option("--modes", modes, "Modes to run (default all)")->check(CLI::IsMember(all));
  CLI11_PARSE(app, argc, argv);
  if (!csfa::experiments::knownPieces(only, "creases")) return 2;
  std::filesystem::create_directories(out);
  std::vector<Row> rows;
  std::vector<std::pair<std::string, std::array<std::array<std::size_t, 2>, kBins>>> bands;
  for (const auto& info : csfa::meshes::pieces()) {
    if (!only.empty() && std::find(only.begin(), only.end(), info.name) == only.end()) continue;
    const csfa::TriangleMesh mesh = csfa::meshes::makePiece(info.name);
    for (const auto& mode : modes) {
      std::cerr << "creases: " << info.name << " " << mode << "\n";
      rows.push_back(scan(mesh, info.name, mode));
      if (info.creased && mode == "online" && rows.back().error.empty())
        bands.emplace_back(info.name, band(mesh, rows.back().points, 3.0));
      rows.back().points.clear();
    }
  }
  std::ofstream csv(out + "/creases.csv");
  csv << "piece,mode,coverage,coverage_raster,over_sampling,largest_gap_mm,points,probes,retries,"
         "retries_with_data,along,along_with_data,sharp_turns,path_per_probe_d,path_mm,error\n";
  std::ofstream md(out + "/creases.md");
  md << "# Creases: coverage by piece and mode (d = 3 mm, tri-laser)\n\n"
     << "Made by `experiments/creases.cpp` (its header has the modes and the command). Coverage: ground-"
        "truth samples within d of a point (rim band excluded); raster: within d/sqrt(2); over-sampling: "
        "points d^2 / area; path: sensor-origin moves between probes, over probes x d.\n\n"
     << "| piece | mode | coverage % | raster % | over-sampling | largest gap mm | points | probes | "
        "retries | with data | along | with data | sharp turns | path / probes·d | path m |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (const Row& r : rows) {
    if (!r.error.empty()) {
      csv << r.piece << "," << r.mode << ",,,,,,,,,,,,\"" << r.error << "\"\n";
      md << "| " << r.piece << " | " << r.mode << " | " << r.error << " ||||||||||||\n";
      continue;
    }
    const csfa::CoverageReport& c = r.coverage;
    std::snprintf(line, sizeof line, "%s,%s,%.6f,%.6f,%.4f,%.3f,%zu,%zu,%zu,%zu,%zu,%zu,%zu,%.4f,%.1f,\n",
                  r.piece.c_str(), r.mode.c_str(), c.coverage, c.rasterCoverage, c.overSampling, c.largestGap,
                  c.points, r.probes, r.retries, r.retriesWithData, r.along, r.alongWithData, r.sharpTurns,
                  r.pathPerProbe, r.pathLength);
    csv << line;
    std::snprintf(
        line, sizeof line,
        "| %s | %s | %.2f | %.2f | %.3f | %.2f | %zu | %zu | %zu | %zu | %zu | %zu | %zu | %.2f | %.2f "
        "|\n",
        r.piece.c_str(), r.mode.c_str(), 100 * c.coverage, 100 * c.rasterCoverage, c.overSampling,
        c.largestGap, c.points, r.probes, r.retries, r.retriesWithData, r.along, r.alongWithData,
        r.sharpTurns, r.pathPerProbe, r.pathLength / 1000.0);
    md << line;
  }
  std::ofstream bandCsv(out + "/band.csv");
  bandCsv << "piece,from_mm,to_mm,samples,uncovered\n";
  md << "\n## Where the online mode misses: uncovered samples by distance to the nearest crease line\n\n"
     << "Ground-truth samples outside the rim band, binned by distance u to the nearest mesh edge whose "
        "faces turn by more than 30 degrees; per bin: uncovered / samples (`band.csv`).\n\n| piece |";
  for (int b = 0; b < kBins; ++b)
    md << (b + 1 < kBins ? " " + std::to_string(b) + "-" + std::to_string(b + 1) : " >= 10") << " |";
  md << " all |\n|---|";
  for (int b = 0; b <= kBins; ++b) md << "---|";
  md << "\n";
  for (const auto& [piece, bins] : bands) {
    md << "| " << piece << " |";
    std::size_t all = 0, missed = 0;
    for (int b = 0; b < kBins; ++b) {
      bandCsv << piece << "," << b << "," << (b + 1 < kBins ? std::to_string(b + 1) : "inf") << ","
              << bins[b][0] << "," << bins[b][1] << "\n";
      md << " " << bins[b][1] << " / " << bins[b][0] << " |";
      all += bins[b][0];
      missed += bins[b][1];
    }
    md << " " << missed << " / " << all << " |\n";
  }
  std::cerr << "creases: wrote " << out << "/creases.csv, creases.md and band.csv\n";
  return 0;
}
