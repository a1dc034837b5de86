// Beyond the paper: the path each probe order drives (issue "Scanline variant, preferred direction ...").
// For every piece and order (lifo, scanline, shortest) and memory (the Eq. (3) leaf from the piece's
// analytic kappa, and --online), one scan at d = 3 mm: probes, path length over probes x d, the
// re-arrangements (moves longer than 2 d) and their share of the path, coverage, and with --robot the
// UR10e's scan time, push-backs and transits (base at (-650, 0, -300), the tests' placement) on the
// --online rows (the Eq. (3) rows over-sample 2.5-3.4 times on the curved pieces, and the robot's time
// follows the probes).
// Outputs in --out (default notebooks-exports/path-order): path_order.csv, one row per piece, memory and
// order, and path_order.md, the same as a table.
// Command (from the build folder; a few minutes, the robot runs most of it):
//   ./experiments/path_order --out ../notebooks-exports/path-order [--robot] [--pieces ...] [--orders ...]
#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "csfa/meshes/test_pieces.h"
#include "csfa/planner/csfa.h"
#include "csfa/scan/simulated_scan.h"

namespace {

struct Row {
  std::string piece, memory, order;
  std::size_t probes = 0, rearrangements = 0;
  double pathPerProbe = 0, rearrangementShare = 0, coverage = 0;
  double scanSeconds = -1;  // robot, -1 without
  std::size_t pushBacks = 0, transits = 0;
};

Row run(const std::string& piece, bool online, csfa::ProbeOrder order, bool robot) {
  csfa::SimulatedScanOptions o;
  o.step = 3.0;
  if (online)
    o.online = true;
  else
    o.kappa = csfa::meshes::pieceInfo(piece).kappaMax;
  o.order = order;
  if (robot) {
    o.robot.model = "ur10e";
    o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(-650.0, 0.0, -300.0));
  }
  const csfa::SimulatedScan s = csfa::simulateScan(csfa::meshes::makePiece(piece), o);
  Row r{piece, online ? "online" : "eq3", csfa::toString(order)};
  r.probes = s.path.probes;
  r.pathPerProbe = s.path.pathLength / (double(s.path.probes) * o.step);
  r.rearrangements = s.path.rearrangements;
  r.rearrangementShare = s.path.pathLength > 0 ? s.path.rearrangementLength / s.path.pathLength : 0.0;
  r.coverage = s.coverage.coverage;
  if (s.robot) {
    r.scanSeconds = s.robot->totalSeconds();
    r.pushBacks = s.robot->pushBacks;
    r.transits = s.robot->transits;
  }
  return r;
}

void write(const std::vector<Row>& rows, const std::filesystem::path& out) {
  std::ofstream csv(out / "path_order.csv");
  std::ofstream md(out / "path_order.md");
  csv << "piece,memory,order,probes,path_per_probe_d,rearrangements,rearrangement_share,coverage,"
         "robot_scan_time_s,push_backs,transits\n";
  md << "| piece | memory | order | probes | path / probes·d | moves > 2d | their share | coverage | robot s "
        "| push-backs | transits |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (const Row& r : rows) {
    std::snprintf(line, sizeof line, "%s,%s,%s,%zu,%.4f,%zu,%.4f,%.6f,%.1f,%zu,%zu\n", r.piece.c_str(),
                  r.memory.c_str(), r.order.c_str(), r.probes, r.pathPerProbe, r.rearrangements,
                  r.rearrangementShare, r.coverage, r.scanSeconds, r.pushBacks, r.transits);
    csv << line;
    const bool robot = r.scanSeconds >= 0;
    std::snprintf(
        line, sizeof line, "| %s | %s | %s | %zu | %.3f | %zu | %.1f %% | %.3f %% | %s | %s | %s |\n",
        r.piece.c_str(), r.memory.c_str(), r.order.c_str(), r.probes, r.pathPerProbe, r.rearrangements,
        100 * r.rearrangementShare, 100 * r.coverage,
        robot ? std::to_string(int(r.scanSeconds + 0.5)).c_str() : "-",
        robot ? std::to_string(r.pushBacks).c_str() : "-", robot ? std::to_string(r.transits).c_str() : "-");
    md << line;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Path length, re-arrangements and coverage per probe order and piece"};
  std::string out = "notebooks-exports/path-order";
  bool robot = false;
  std::vector<std::string> pieces{
      "flat_plate", "plate_with_voids", "plate_with_cutout", "aerofoil", "bowl", "sphere", "saddle"};
  app.add_option("--out", out, "Output folder");
  app.add_flag("--robot", robot,
               "Also drive the UR10e on the --online rows (scan time, push-backs, transits)");
  app.add_option("--pieces", pieces, "Pieces to scan")->delimiter(',');
  std::vector<std::string> orders{"lifo", "scanline", "shortest"};
  app.add_option("--orders", orders, "Probe orders to run (lifo, scanline, shortest)")->delimiter(',');
  std::vector<std::string> memories{"eq3", "online"};
  app.add_option("--memories", memories, "Memories to run (eq3: the Eq. (3) leaf, online)")
      ->delimiter(',')
      ->check(CLI::IsMember({"eq3", "online"}));
  CLI11_PARSE(app, argc, argv);
  std::filesystem::create_directories(out);
  std::vector<Row> rows;
  for (const std::string& piece : pieces)
    for (bool online : {false, true}) {
      if (std::find(memories.begin(), memories.end(), online ? "online" : "eq3") == memories.end()) continue;
      for (const std::string& name : orders) {
        const csfa::ProbeOrder order = csfa::parseProbeOrder(name);
        rows.push_back(run(piece, online, order, robot && online));
        const Row& r = rows.back();
        std::cerr << piece << " " << r.memory << " " << r.order << ": " << r.pathPerProbe << " x probes·d, "
                  << 100 * r.rearrangementShare << " % in moves > 2d, coverage " << 100 * r.coverage
                  << " %\n";
      }
    }
  write(rows, out);
  return 0;
}
