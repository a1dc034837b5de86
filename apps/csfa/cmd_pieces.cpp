// csfa pieces: the toolkit's main job. Scans every built-in test piece with its own maximum curvature
// (Eq. 3 leaf), or, for the pieces with sharp creases, with --online --crease-retry on (a crease has no
// finite curvature, and the Eq. 3 leaf stops at the first one), and prints one table row per piece.
#include <cstdio>
#include <iostream>

#include "command.h"
#include "csfa/error.h"
#include "csfa/io/scan_files.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"

namespace csfa::cli {
namespace {

struct PiecesArgs {
  double step = 3.0;
  std::string out;
  std::uint64_t seed = 1;
  bool quiet = false;
};

// The scan options of one piece: its own Eq. (3) leaf, or online with crease retries when creased.
SimulatedScanOptions pieceOptions(const meshes::PieceInfo& info, const PiecesArgs& a) {
  SimulatedScanOptions o;
  o.step = a.step;
  if (info.creased) {
    o.online = true;
    o.creaseRetry = "on";
  } else {
    o.kappa = info.kappaMax;
  }
  o.sensor.beams.seed = a.seed;
  return o;
}

// Every piece's options checked before the table starts, so a bad --step prints no half table. A step
// too large for a piece's own curvature (Eq. (3)) is the step's fault, named with the piece.
void checkEveryPiece(const PiecesArgs& a) {
  for (const auto& info : meshes::pieces()) {
    try {
      validate(pieceOptions(info, a));
    } catch (const ParameterError& e) {
      if (e.option() != "kappa") throw;
      throw InputError("--step: too large for " + info.name + " (maximum curvature " +
                       formatNumber(info.kappaMax) + " 1/mm): " + e.detail());
    }
  }
}

void run(const PiecesArgs& a) {
  if (a.quiet) setQuiet(true);
  checkEveryPiece(a);
  std::optional<StagedFolder> folder;
  if (!a.out.empty()) folder.emplace(a.out, std::vector<std::string>{"pieces.csv"});
  std::string csv = "piece,points,coverage,largest_gap_mm,over_sampling,aliased,probes,scan_s,mode\n";
  std::printf("%-24s %9s %9s %8s %9s %9s %9s %8s  %s\n", "piece", "points", "coverage", "gap_mm", "oversamp",
              "aliased", "probes", "time_s", "mode");
  for (const auto& info : meshes::pieces()) {
    const SimulatedScanOptions o = pieceOptions(info, a);
    const char* mode = info.creased ? "online+crease-retry" : "eq3";
    progress("pieces: scanning " + info.name);
    const SimulatedScan s = simulateScan(meshes::makePiece(info.name), o);
    char row[256];
    std::snprintf(row, sizeof row, "%-24s %9zu %8.3f%% %8.2f %9.2f %9zu %9zu %8.2f  %s\n", info.name.c_str(),
                  s.scan.points.size(), 100.0 * s.coverage.coverage, s.coverage.largestGap,
                  s.coverage.overSampling, s.scan.aliased, s.scan.probeCount(), s.scanSeconds, mode);
    std::fputs(row, stdout);
    std::fflush(stdout);
    std::snprintf(row, sizeof row, "%s,%zu,%.6f,%.4f,%.4f,%zu,%zu,%.3f,%s\n", info.name.c_str(),
                  s.scan.points.size(), s.coverage.coverage, s.coverage.largestGap, s.coverage.overSampling,
                  s.scan.aliased, s.scan.probeCount(), s.scanSeconds, mode);
    csv += row;
    if (folder) writePointCloudPly(folder->file(info.name + ".ply"), s.scan.points, s.scan.normals);
  }
  if (folder) {
    writeText(folder->file("pieces.csv"), csv);
    writeText(folder->file("run.json"),
              "{\"command\": \"csfa pieces\", \"step_mm\": " + std::to_string(a.step) + "}\n");
    folder->commit();
  }
}

const CommandRegistration kPieces{"pieces",
                                  "Scan every built-in test piece (Eq. 3 leaf from its curvature; creased "
                                  "ones online with crease retries) and print a table",
                                  [](CLI::App& sub) {
                                    auto a = std::make_shared<PiecesArgs>();
                                    sub.add_option("--step", a->step, "Step d, mm")->default_val(3.0);
                                    sub.add_option("--seed", a->seed, "Sensor noise seed")->default_val(1);
                                    sub.add_option("--out", a->out,
                                                   "Also write pieces.csv and each piece's cloud here");
                                    sub.add_flag("--quiet", a->quiet, "No progress on stderr");
                                    return [a] { run(*a); };
                                  }};

}  // namespace
}  // namespace csfa::cli
