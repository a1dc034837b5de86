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
//                  and the range camera's (robot/transit_planner.h, robot/range_camera.h), the safe
//                  point only when planning fails, targets with no IK branch clear of them tried at the
//                  stand-off +- 4 mm and tilted (20, then 40 deg), and otherwise skipped, the camera's
//                  unreached points near a skipped target handed to the planner
// Creased pieces scan with the crease retries (as `csfa pieces` does). The true collisions come from
// the collision check against the mesh (robot/collision_model.h), which the planner and the avoidance
// never see.
//
// Inputs: none. Outputs, in --out (default notebooks-exports/robot): table.csv and table.md, one row per
// (piece, base, policy): true collisions (moves that touch), min clearance mm, coverage, robot scan
// time s (motion + dwell), transits, unwinds, avoidance (planned transits, planned steps, via the safe
// point, IK-branch changes, blocked, skipped and shifted-stand-off targets), the measuring
// configurations in contact with the mesh (moves that end at a probe, checked at their end only), the
// coverage of the readings taken at every other probe (coverage_clear), and the wall seconds of the
// scan and of the check. Scans run in parallel (TBB); each is deterministic, so
// the table equals a serial run's apart from the seconds columns.
//
// Part of the table: --pieces P1,P2 and --policies avoid,... run only those rows; with --merge the rows
// of the table.csv already in --out are kept and only the rows run are replaced (rows from an older
// table lack the newer columns, "-" in table.md). Unknown names are an error (exit 2). --avoid-margin M
// runs the avoiding rows with that margin (default the toolkit's 10 mm; outside [0, 200] is exit 2).
//
// Command (from the build folder; about three minutes on two shared cores at the default 6 mm step,
// twice the toolkit's 3 mm, to keep it short):
//   ./experiments/robot_study --threads 2 --out ../notebooks-exports/robot
// Only the avoiding rows, merged into the existing table:
//   nice ./experiments/robot_study --threads 1 --policies avoid --merge --out ../notebooks-exports/robot
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "csfa/meshes/test_pieces.h"
#include "csfa/robot/collision_model.h"
#include "csfa/robot/robot_setup.h"
#include "csfa/scan/simulated_scan.h"
#include "robot_rows.h"

namespace {

const char* const kPolicies[] = {"plain", "motion-limit", "avoid"};

struct Row {
  std::string piece;
  Eigen::Vector3d base;
  int policy = 0;
  std::string error;
  csfa::SimulatedScan scan;
};

using csfa::experiments::baseName;

const char* const kHeader =
    "piece,base_mm,policy,collisions,moves,min_clearance_mm,coverage,scan_time_s,transits,unwinds,"
    "planned_transits,planned_moves,via_safe_point,branch_changes,blocked_targets,scan_wall_s,check_wall_s,"
    "skipped_targets,shifted_standoffs,measuring_contacts,tilted_poses,camera_points,seen_targets,"
    "coverage_clear";
constexpr std::size_t kColumns = 24;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// One table.csv row (kColumns fields).
std::vector<std::string> csvFields(const Row& r) {
  std::vector<std::string> f{r.piece, baseName(r.base), kPolicies[r.policy]};
  if (!r.error.empty() || !r.scan.robot || !r.scan.robot->truth) {
    f.push_back("error: " + r.error);
    f.resize(kColumns);
    return f;
  }
  const csfa::RobotScanReport& rr = *r.scan.robot;
  const csfa::ScanCollisions& t = *rr.truth;
  const csfa::AvoidanceReport a = rr.avoidance.value_or(csfa::AvoidanceReport{});
  char line[512];
  std::snprintf(line, sizeof line,
                "%zu,%zu,%.1f,%.4f,%.1f,%zu,%zu,%zu,%zu,%zu,%zu,%zu,%.2f,%.2f,%zu,%zu,%zu,%zu,%zu,%zu,%.4f",
                t.collisions, rr.moves.size(), t.minClearance, r.scan.coverage.coverage, rr.totalSeconds(),
                rr.transits, rr.unwinds, a.plannedTransits, a.plannedMoves, a.viaSafePoint, a.branchChanges,
                a.blockedTargets, r.scan.scanSeconds, t.seconds, a.skippedTargets, a.shiftedStandoffs,
                t.measuringContacts, a.tiltedPoses, a.cameraPoints, a.seenTargets, t.clearCoverage);
  for (const std::string& v : split(line)) f.push_back(v);
  return f;
}

// The table.md row of a table.csv row (fields padded to kColumns; an empty field was not measured).
std::string mdLine(std::vector<std::string> f) {
  f.resize(kColumns);
  const auto or_ = [](const std::string& v) { return v.empty() ? std::string("-") : v; };
  if (f[3].rfind("error", 0) == 0)
    return "| " + f[0] + " | " + f[1] + " | " + f[2] + " | " + f[3] + " ||||||||||||";
  char cov[32], time[32], mclr[32], clear[32] = "-";
  std::snprintf(cov, sizeof cov, "%.2f%%", 100.0 * std::stod(f[6]));
  if (!f[23].empty()) std::snprintf(clear, sizeof clear, "%.2f%%", 100.0 * std::stod(f[23]));
  std::snprintf(time, sizeof time, "%.0f", std::stod(f[7]));
  std::snprintf(mclr, sizeof mclr, "%.1f", std::stod(f[5]));
  const std::string avoid = f[2] == "avoid" ? f[10] + " / " + f[11] + " / " + f[12] + " / " + f[13] + " / " +
                                                  f[14] + " / " + or_(f[17]) + " / " + or_(f[18]) + " / " +
                                                  or_(f[20]) + " / " + or_(f[21]) + " / " + or_(f[22])
                                            : "-";
  return "| " + f[0] + " | " + f[1] + " | " + f[2] + " | " + f[3] + " | " + or_(f[19]) + " | " + f[4] +
         " | " + mclr + " | " + cov + " | " + clear + " | " + time + " | " + f[8] + " | " + f[9] + " | " +
         avoid + " | " + f[15] + " | " + f[16] + " |";
}

// Writes table.csv and table.md. With `merge`, the rows of the table.csv already in `dir` are kept in
// their order and only those of the same (piece, base, policy) as a new row are replaced (new rows not
// in it are appended); rows of an older table lack the newer columns (left empty, "-" in table.md).
void writeTables(const std::vector<Row>& rows, const std::filesystem::path& dir, bool merge) {
  std::vector<std::vector<std::string>> table;
  if (merge) {
    std::ifstream old(dir / "table.csv");
    std::string line;
    std::getline(old, line);  // header
    while (std::getline(old, line))
      if (!line.empty()) table.push_back(split(line));
  }
  for (const Row& r : rows) {
    std::vector<std::string> f = csvFields(r);
    const auto same = [&](const std::vector<std::string>& t) {
      return t.size() >= 3 && t[0] == f[0] && t[1] == f[1] && t[2] == f[2];
    };
    const auto at = std::find_if(table.begin(), table.end(), same);
    if (at != table.end())
      *at = std::move(f);
    else
      table.push_back(std::move(f));
  }
  std::ofstream csv(dir / "table.csv"), md(dir / "table.md");
  csv << kHeader << '\n';
  md << "| piece | base mm | policy | collisions | at measuring poses | moves | min clear. mm | coverage | "
        "coverage at clear poses | "
        "scan time s | transits | unwinds | planned tr. / steps / via safe / branch / blocked / skipped / "
        "shifted / tilted / camera points / seen targets | scan wall s | check wall s |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::vector<std::string>& f : table) {
    f.resize(kColumns);
    for (std::size_t i = 0; i < f.size(); ++i) csv << (i ? "," : "") << f[i];
    csv << '\n';
    md << mdLine(f) << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"True UR10e collisions per test piece under the plain, motion-limit and avoiding policies"};
  std::string out = "notebooks-exports/robot";
  double step = 6.0, motionLimit = 0.5;
  double margin = csfa::AvoidanceOptions{}.margin;
  int threads = 0;
  std::vector<std::string> only, policies;
  bool merge = false;
  app.add_option("--out", out, "Output folder for table.csv and table.md");
  app.add_option("--step", step, "Step d, mm (default 6: twice the toolkit's, to keep the study short)");
  app.add_option("--motion-limit", motionLimit, "The motion-limit policy's --motion-limit, rad");
  app.add_option("--avoid-margin", margin,
                 "The avoiding policy's --avoid-margin, mm (default: the toolkit's); [0, 200]");
  app.add_option("--threads", threads, "Scans in parallel (0: all cores)");
  app.add_option("--pieces", only, "Only these pieces")->delimiter(',');
  app.add_option("--policies", policies, "Only these policies (plain, motion-limit, avoid)")->delimiter(',');
  app.add_flag("--merge", merge,
               "Replace only the rows run in the table.csv already in --out (the others are kept)");
  CLI11_PARSE(app, argc, argv);
  const std::vector<Eigen::Vector3d> bases = csfa::experiments::robotBases();
  for (const std::string& p : policies)
    if (std::find(std::begin(kPolicies), std::end(kPolicies), p) == std::end(kPolicies)) {
      std::cerr << "robot_study: --policies: unknown policy '" << p << "' (plain, motion-limit, avoid)\n";
      return 2;
    }
  if (!csfa::experiments::knownPieces(only, "robot_study")) return 2;
  if (!(margin >= 0.0 && margin <= 200.0)) {
    std::cerr << "robot_study: --avoid-margin: must be in [0, 200] mm, got " << margin << '\n';
    return 2;
  }
  if (merge && !std::filesystem::exists(std::filesystem::path(out) / "table.csv")) {
    std::cerr << "robot_study: --merge: no table.csv in " << out << '\n';
    return 2;
  }

  std::vector<Row> rows;
  for (const csfa::meshes::PieceInfo& p : csfa::meshes::pieces()) {
    if (!only.empty() && std::find(only.begin(), only.end(), p.name) == only.end()) continue;
    for (const Eigen::Vector3d& b : bases)
      for (int policy = 0; policy < 3; ++policy)
        if (policies.empty() ||
            std::find(policies.begin(), policies.end(), kPolicies[policy]) != policies.end())
          rows.push_back({p.name, b, policy, {}, {}});
  }
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  const auto t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(std::size_t{0}, rows.size(), [&](std::size_t i) {
    Row& r = rows[i];
    try {
      const csfa::TriangleMesh mesh = csfa::meshes::makePiece(r.piece);
      csfa::SimulatedScanOptions o = csfa::experiments::robotRowOptions(
          csfa::meshes::pieceInfo(r.piece), r.base, static_cast<csfa::experiments::RobotPolicy>(r.policy),
          step, motionLimit);
      o.robot.avoidance.margin = margin;
      r.scan = csfa::simulateScan(mesh, o);
    } catch (const std::exception& e) {
      r.error = e.what();
    }
  });
  std::filesystem::create_directories(out);
  writeTables(rows, out, merge);
  std::cerr << "robot_study: " << rows.size() << " scans in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s -> " << out
            << '\n';
  return 0;
}
