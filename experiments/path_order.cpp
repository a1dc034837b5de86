// Beyond the paper: the path each probe order drives.
// For every piece and order (lifo, scanline, shortest) and memory (the Eq. (3) leaf from the piece's
// analytic kappa, and --online), one scan at d = 3 mm: probes, path length over probes x d (the sensor's,
// and the targets' on the part: the sensor's is the targets' scaled by the stand-off's (R + s) / R over a
// convex radius R, so on the sphere a raster of d steps drives 1.2 x probes·d), the sensor's path in m,
// the re-arrangements (moves longer than 2 d) and their share of the path, coverage, and with --robot the
// UR10e's scan time, push-backs and transits (base at --base, default (-650, 0, -300), the tests'
// placement) on the --online rows (the Eq. (3) rows over-sample 2.5-3.4 times on the curved pieces, and
// the robot's time follows the probes). With --seeds N the robot rows are scanned again with sensor
// seeds 2..N: the noise moves every normal a little and the path follows, so one seed's scan time is one
// sample; the mean, least and most over seeds 1..N go in their own columns, and for scanline and
// shortest the number of seeds at which the order was faster than lifo and the difference from lifo's
// time with its standard error (paired by seed). --orders shortest_parallel, shortest_arm and
// shortest_stagger add the shortest order with --parallel-rows, --arm-rows or --stagger-rows on the
// --online rows.
// Outputs in --out (default notebooks-exports/path-order): path_order.csv, one row per piece, memory and
// order, and path_order.md, the same as a table.
// Command (from the build folder; under a minute):
//   ./experiments/path_order --out ../notebooks-exports/path-order [--robot [--seeds 20]] [--pieces ...]
//   [--orders ...]
#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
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
#include "known_pieces.h"

namespace {

struct Row {
  std::string piece, memory, order;
  std::size_t probes = 0, rearrangements = 0;
  double pathPerProbe = 0, rearrangementShare = 0, coverage = 0;
  double targetPathPerProbe = 0;  // the targets' path on the part over probes·d
  double pathMetres = 0;          // the sensor's path, m
  double scanSeconds = -1;        // robot, -1 without
  std::size_t pushBacks = 0, transits = 0;
  // Robot scan time over sensor seeds 1..--seeds (the noise moves every normal a little, and the path
  // follows): mean, least and most, s; -1 without.
  double meanSeconds = -1, minSeconds = -1, maxSeconds = -1;
  std::vector<double> seedSeconds;  // by seed 1..--seeds
  // Seeds at which this order's robot scan was faster than lifo's on the same piece and memory (paired
  // by seed; the noise is the same for both); -1 without a lifo row.
  long fasterThanLifo = -1;
  // This order's scan time less lifo's, paired by seed: mean and its standard error (with two or more
  // seeds), s; NaN without a lifo row.
  double pairedDifference = std::nan(""), pairedError = std::nan("");
};

// The orders' names in --orders and in the table: lifo, scanline, shortest, and on the --online rows
// shortest_parallel (with CsfaOptions::parallelRows), shortest_arm (with CsfaOptions::armRows; the
// same as shortest without --robot) and shortest_stagger (with CsfaOptions::staggerRows).
const std::vector<std::string> kOrders{"lifo",         "scanline",        "shortest", "shortest_parallel",
                                       "shortest_arm", "shortest_stagger"};
bool withRules(const std::string& order) { return order.rfind("shortest_", 0) == 0; }

// `base`: the UR10e's with `robot` (--base), mm.
csfa::SimulatedScanOptions scanOptions(const std::string& piece, bool online, const std::string& order,
                                       bool robot, const Eigen::Vector3d& base) {
  csfa::SimulatedScanOptions o;
  o.step = 3.0;
  if (online)
    o.online = true;
  else
    o.kappa = csfa::meshes::pieceInfo(piece).kappaMax;
  o.order = csfa::parseProbeOrder(withRules(order) ? "shortest" : order);
  o.parallelRows = order == "shortest_parallel";
  o.armRows = order == "shortest_arm" && robot;  // needs the robot; without it, as shortest
  o.staggerRows = order == "shortest_stagger";
  if (robot) {
    o.robot.model = "ur10e";
    o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(base));
  }
  return o;
}

Row run(const std::string& piece, bool online, const std::string& order, bool robot,
        const Eigen::Vector3d& base, std::uint64_t seeds) {
  csfa::SimulatedScanOptions o = scanOptions(piece, online, order, robot, base);
  const csfa::TriangleMesh mesh = csfa::meshes::makePiece(piece);
  const csfa::SimulatedScan s = csfa::simulateScan(mesh, o);
  Row r;
  r.piece = piece;
  r.memory = online ? "online" : "eq3";
  r.order = order;
  r.probes = s.path.probes;
  r.pathPerProbe = s.path.pathLength / (double(s.path.probes) * o.step);
  r.targetPathPerProbe = s.path.targetPathLength / (double(s.path.probes) * o.step);
  r.pathMetres = s.path.pathLength / 1000.0;
  r.rearrangements = s.path.rearrangements;
  r.rearrangementShare = s.path.pathLength > 0 ? s.path.rearrangementLength / s.path.pathLength : 0.0;
  r.coverage = s.coverage.coverage;
  if (s.robot) {
    r.scanSeconds = s.robot->totalSeconds();
    r.pushBacks = s.robot->pushBacks;
    r.transits = s.robot->transits;
    double sum = r.scanSeconds;
    r.minSeconds = r.maxSeconds = r.scanSeconds;
    r.seedSeconds.push_back(r.scanSeconds);
    for (std::uint64_t seed = 2; seed <= seeds; ++seed) {
      o.sensor.beams.seed = seed;
      const double t = csfa::simulateScan(mesh, o).robot->totalSeconds();
      r.seedSeconds.push_back(t);
      sum += t;
      r.minSeconds = std::min(r.minSeconds, t);
      r.maxSeconds = std::max(r.maxSeconds, t);
    }
    r.meanSeconds = sum / double(seeds);
  }
  return r;
}

void write(const std::vector<Row>& rows, const std::filesystem::path& out, std::uint64_t seeds) {
  std::ofstream csv(out / "path_order.csv");
  std::ofstream md(out / "path_order.md");
  csv << "piece,memory,order,probes,path_per_probe_d,target_path_per_probe_d,path_length_m,rearrangements,"
         "rearrangement_share,coverage,"
         "robot_scan_time_s,push_backs,transits,robot_seeds,robot_scan_time_mean_s,robot_scan_time_min_s,"
         "robot_scan_time_max_s,robot_faster_than_lifo_seeds,robot_minus_lifo_mean_s,robot_minus_lifo_se_s\n";
  md << "| piece | memory | order | probes | path / probes·d | targets' path / probes·d | path m | moves > "
        "2d | their share | coverage | robot s "
        "| push-backs | transits | robot s, seeds 1-"
     << seeds << ": mean (least-most) | faster than lifo at | less lifo's, paired: mean ± s.e. |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char line[512];
  const auto whole = [](double v) { return std::to_string(static_cast<long>(v + 0.5)); };
  for (const Row& r : rows) {
    const bool robot = r.scanSeconds >= 0;
    std::snprintf(
        line, sizeof line,
        "%s,%s,%s,%zu,%.4f,%.4f,%.2f,%zu,%.4f,%.6f,%.1f,%zu,%zu,%llu,%.1f,%.1f,%.1f,%ld,%.1f,%.1f\n",
        r.piece.c_str(), r.memory.c_str(), r.order.c_str(), r.probes, r.pathPerProbe, r.targetPathPerProbe,
        r.pathMetres, r.rearrangements, r.rearrangementShare, r.coverage, r.scanSeconds, r.pushBacks,
        r.transits, robot ? static_cast<unsigned long long>(seeds) : 0ull, r.meanSeconds, r.minSeconds,
        r.maxSeconds, r.fasterThanLifo, r.pairedDifference, r.pairedError);
    csv << line;
    char paired[64] = "-";
    if (std::isfinite(r.pairedDifference) && std::isfinite(r.pairedError))
      std::snprintf(paired, sizeof paired, "%.1f ± %.1f", r.pairedDifference, r.pairedError);
    const std::string spread =
        robot ? whole(r.meanSeconds) + " (" + whole(r.minSeconds) + "-" + whole(r.maxSeconds) + ")" : "-";
    const std::string faster =
        r.fasterThanLifo >= 0 ? std::to_string(r.fasterThanLifo) + " of " + std::to_string(seeds) : "-";
    std::snprintf(line, sizeof line,
                  "| %s | %s | %s | %zu | %.3f | %.3f | %.1f | %zu | %.1f %% | %.3f %% | %s | %s | %s | %s | "
                  "%s | %s |\n",
                  r.piece.c_str(), r.memory.c_str(), r.order.c_str(), r.probes, r.pathPerProbe,
                  r.targetPathPerProbe, r.pathMetres, r.rearrangements, 100 * r.rearrangementShare,
                  100 * r.coverage, robot ? whole(r.scanSeconds).c_str() : "-",
                  robot ? std::to_string(r.pushBacks).c_str() : "-",
                  robot ? std::to_string(r.transits).c_str() : "-", spread.c_str(), faster.c_str(), paired);
    md << line;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Path length, re-arrangements and coverage per probe order and piece"};
  std::string out = "notebooks-exports/path-order";
  bool robot = false;
  std::vector<std::string> pieces{
      "flat_plate", "plate_with_voids", "plate_with_cutout",      "aerofoil", "bowl", "sphere",
      "saddle",     "pipe_with_hole",   "doubly_curved_aerofoil", "torus"};
  app.add_option("--out", out, "Output folder");
  app.add_flag("--robot", robot,
               "Also drive the UR10e on the --online rows (scan time, push-backs, transits)");
  std::vector<double> base{-650.0, 0.0, -300.0};  // the tests' placement
  app.add_option("--base", base, "X,Y,Z: the UR10e's base with --robot, mm (default -650,0,-300)")
      ->delimiter(',')
      ->expected(3)
      ->check(CLI::Range(-1e4, 1e4));
  app.add_option("--pieces", pieces, "Pieces to scan")->delimiter(',');
  std::vector<std::string> orders{"lifo", "scanline", "shortest"};
  app.add_option(
         "--orders", orders,
         "Probe orders to run (lifo, scanline, shortest; on the --online rows also "
         "shortest_parallel: with --parallel-rows, shortest_arm: with --arm-rows, and shortest_stagger: with "
         "--stagger-rows)")
      ->delimiter(',')
      ->check(CLI::IsMember(kOrders));
  std::vector<std::string> memories{"eq3", "online"};
  app.add_option("--memories", memories, "Memories to run (eq3: the Eq. (3) leaf, online)")
      ->delimiter(',')
      ->check(CLI::IsMember({"eq3", "online"}));
  std::uint64_t seeds = 1;
  app.add_option("--seeds", seeds,
                 "Robot rows: also scan with sensor seeds 2..N and report the scan time's mean, least and "
                 "most over seeds 1..N")
      ->check(CLI::Range(1, 100));
  CLI11_PARSE(app, argc, argv);
  const Eigen::Vector3d robotBase(base[0], base[1], base[2]);
  if (!robotBase.allFinite()) {
    std::cerr << "path_order: --base: must be three finite numbers, mm\n";
    return 2;
  }
  if (!csfa::experiments::knownPieces(pieces, "path_order")) return 2;
  std::filesystem::create_directories(out);
  std::vector<Row> rows;
  for (const std::string& piece : pieces)
    for (bool online : {false, true}) {
      if (std::find(memories.begin(), memories.end(), online ? "online" : "eq3") == memories.end()) continue;
      for (const std::string& name : orders) {
        if (withRules(name) && !online) continue;  // the Eq. (3) leaf keeps no lattice of rows
        rows.push_back(run(piece, online, name, robot && online, robotBase, seeds));
        const Row& r = rows.back();
        std::cerr << piece << " " << r.memory << " " << r.order << ": " << r.pathPerProbe << " x probes·d, "
                  << 100 * r.rearrangementShare << " % in moves > 2d, coverage " << 100 * r.coverage
                  << " %\n";
      }
    }
  for (Row& r : rows) {
    if (r.order == "lifo" || r.seedSeconds.empty()) continue;
    for (const Row& lifo : rows)
      if (lifo.order == "lifo" && lifo.piece == r.piece && lifo.memory == r.memory &&
          lifo.seedSeconds.size() == r.seedSeconds.size()) {
        r.fasterThanLifo = 0;
        std::vector<double> d;
        for (std::size_t i = 0; i < r.seedSeconds.size(); ++i)
          d.push_back(r.seedSeconds[i] - lifo.seedSeconds[i]);
        double mean = 0.0;
        for (const double v : d) mean += v / double(d.size());
        double squares = 0.0;
        for (const double v : d) squares += (v - mean) * (v - mean);
        r.pairedDifference = mean;
        if (d.size() >= 2) r.pairedError = std::sqrt(squares / double(d.size() - 1) / double(d.size()));
        for (std::size_t i = 0; i < r.seedSeconds.size(); ++i)
          r.fasterThanLifo += r.seedSeconds[i] < lifo.seedSeconds[i];
      }
  }
  write(rows, out, seeds);
  return 0;
}
