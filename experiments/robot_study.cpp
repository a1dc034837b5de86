// The UR10e's true collisions on every test piece, and what avoiding them costs (the paper's Section 3
// names collisions as CSFA's main practical limitation and its protection is a joint-motion limit with a
// fixed safe point).
//
// What it does: for every built-in test piece (`csfa mesh --list`), at each robot base (default the two
// used in the README's tests and the experiments: (-650, 0, -300) and (0, -700, -300) mm), it runs
// `csfa scan --piece P --online --step D --robot ur10e --base B --check-collisions` under three
// policies:
//   plain          no motion limit: every target reached by a straight joint move, no transit
//   motion-limit   --motion-limit L: targets beyond L go through the fixed safe point (the paper's)
//   avoid          --motion-limit L --avoid-collisions: moves planned against the discovered points
//                  (robot/transit_planner.h), the safe point only when planning fails
// Creased pieces scan with the crease retries (as `csfa pieces` does). The true collisions come from
// the collision check against the mesh (robot/collision_model.h), which the planner and the avoidance
// never see.
//
// Inputs: none. Outputs, in --out (default notebooks-exports/robot): table.csv and table.md, one row per
// (piece, base, policy): true collisions (moves that touch), min clearance mm, coverage, robot scan
// time s (motion + dwell), transits, unwinds, avoidance (planned transits, planned steps, via the safe
// point), and the wall seconds of the scan and of the check. Scans run in parallel (TBB); each is
// deterministic, so the table equals a serial run's apart from the seconds columns.
//
// Command (from the build folder; about three minutes on two shared cores at the default 6 mm step,
// twice the toolkit's 3 mm, to keep it short):
//   ./experiments/robot_study --threads 2 --out ../notebooks-exports/robot
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"

namespace {

const char* const kPolicies[] = {"plain", "motion-limit", "avoid"};

struct Row {
  std::string piece;
  Eigen::Vector3d base;
  int policy = 0;
  std::string error;
  csfa::SimulatedScan scan;
};

csfa::SimulatedScanOptions optionsFor(const csfa::meshes::PieceInfo& piece, const Eigen::Vector3d& base,
                                      int policy, double step, double motionLimit) {
  csfa::SimulatedScanOptions o;
  o.step = step;
  o.online = true;
  if (piece.creased) o.creaseRetry = "on";
  o.robot.model = "ur10e";
  o.robot.base = Eigen::Isometry3d(Eigen::Translation3d(base));
  o.robot.checkCollisions = true;
  o.robot.motionLimit = policy >= 1 ? motionLimit : 0.0;  // 0: none
  if (policy == 2) o.robot.avoidCollisions = true;
  return o;
}

std::string baseName(const Eigen::Vector3d& b) {
  char s[64];
  std::snprintf(s, sizeof s, "%g/%g/%g", b.x(), b.y(), b.z());
  return s;
}

void writeTables(const std::vector<Row>& rows, const std::filesystem::path& dir) {
  std::ofstream csv(dir / "table.csv"), md(dir / "table.md");
  csv << "piece,base_mm,policy,collisions,moves,min_clearance_mm,coverage,scan_time_s,transits,unwinds,"
         "planned_transits,planned_moves,via_safe_point,branch_changes,blocked_targets,scan_wall_s,check_"
         "wall_s\n";
  md << "| piece | base mm | policy | collisions | moves | min clear. mm | coverage | scan time s | transits "
        "| "
        "unwinds | planned tr. / steps / via safe / branch / blocked | scan wall s | check wall s |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const std::string head = r.piece + "," + baseName(r.base) + "," + kPolicies[r.policy];
    if (!r.error.empty() || !r.scan.robot || !r.scan.robot->truth) {
      csv << head << ",error: " << r.error << '\n';
      md << "| " << r.piece << " | " << baseName(r.base) << " | " << kPolicies[r.policy]
         << " | error: " << r.error << " |||||||||\n";
      continue;
    }
    const csfa::RobotScanReport& rr = *r.scan.robot;
    const csfa::ScanCollisions& t = *rr.truth;
    const csfa::AvoidanceReport a = rr.avoidance.value_or(csfa::AvoidanceReport{});
    char line[512];
    std::snprintf(line, sizeof line, "%s,%zu,%zu,%.1f,%.4f,%.1f,%zu,%zu,%zu,%zu,%zu,%zu,%zu,%.2f,%.2f",
                  head.c_str(), t.collisions, rr.moves.size(), t.minClearance, r.scan.coverage.coverage,
                  rr.totalSeconds(), rr.transits, rr.unwinds, a.plannedTransits, a.plannedMoves,
                  a.viaSafePoint, a.branchChanges, a.blockedTargets, r.scan.scanSeconds, t.seconds);
    csv << line << '\n';
    const std::string avoid =
        rr.avoidance ? std::to_string(a.plannedTransits) + " / " + std::to_string(a.plannedMoves) + " / " +
                           std::to_string(a.viaSafePoint) + " / " + std::to_string(a.branchChanges) + " / " +
                           std::to_string(a.blockedTargets)
                     : "-";
    std::snprintf(line, sizeof line,
                  "| %s | %s | %s | %zu | %zu | %.1f | %.2f%% | %.0f | %zu | %zu | %s | %.1f | %.1f |",
                  r.piece.c_str(), baseName(r.base).c_str(), kPolicies[r.policy], t.collisions,
                  rr.moves.size(), t.minClearance, 100.0 * r.scan.coverage.coverage, rr.totalSeconds(),
                  rr.transits, rr.unwinds, avoid.c_str(), r.scan.scanSeconds, t.seconds);
    md << line << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"True UR10e collisions per test piece under the plain, motion-limit and avoiding policies"};
  std::string out = "notebooks-exports/robot";
  double step = 6.0, motionLimit = 0.5;
  int threads = 0;
  std::vector<std::string> only;
  app.add_option("--out", out, "Output folder for table.csv and table.md");
  app.add_option("--step", step, "Step d, mm (default 6: twice the toolkit's, to keep the study short)");
  app.add_option("--motion-limit", motionLimit, "The motion-limit policy's --motion-limit, rad");
  app.add_option("--threads", threads, "Scans in parallel (0: all cores)");
  app.add_option("--pieces", only, "Only these pieces")->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  const std::vector<Eigen::Vector3d> bases{{-650.0, 0.0, -300.0}, {0.0, -700.0, -300.0}};

  std::vector<Row> rows;
  for (const csfa::meshes::PieceInfo& p : csfa::meshes::pieces()) {
    if (!only.empty() && std::find(only.begin(), only.end(), p.name) == only.end()) continue;
    for (const Eigen::Vector3d& b : bases)
      for (int policy = 0; policy < 3; ++policy) rows.push_back({p.name, b, policy, {}, {}});
  }
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  const auto t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(std::size_t{0}, rows.size(), [&](std::size_t i) {
    Row& r = rows[i];
    try {
      const csfa::TriangleMesh mesh = csfa::meshes::makePiece(r.piece);
      r.scan = csfa::simulateScan(
          mesh, optionsFor(csfa::meshes::pieceInfo(r.piece), r.base, r.policy, step, motionLimit));
    } catch (const std::exception& e) {
      r.error = e.what();
    }
  });
  std::filesystem::create_directories(out);
  writeTables(rows, out);
  std::cerr << "robot_study: " << rows.size() << " scans in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s -> " << out
            << '\n';
  return 0;
}
