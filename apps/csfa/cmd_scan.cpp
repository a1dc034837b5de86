// csfa scan: one simulated CSFA scan of a mesh, written to an output folder (DESIGN.md "Data flow").
#include <chrono>
#include <cstdio>
#include <iostream>

#include "command.h"
#include "csfa/error.h"
#include "csfa/io/scan_files.h"
#include "csfa/planner/online_curvature.h"
#include "csfa/robot/robot_scan.h"
#include "csfa/scan/simulated_scan.h"
#include "mesh_source.h"

namespace csfa::cli {
namespace {

// --- UR10e in the loop (--robot): options, the scan branch and its outputs --------------------------
struct RobotArgs {
  std::string robot, base, weights;        // "" = no robot
  std::optional<double> motionLimit;       // rad; none = no push-back threshold
  double toolOffset = 100.0, acceleration = 4.0, dwell = 0.05;
  std::size_t candidates = 8;
  double retract = 100.0;
};

void addRobotOptions(CLI::App& sub, RobotArgs& r) {
  sub.add_option("--robot", r.robot, "Drive a simulated robot through the scan (Section 3): ur10e");
  sub.add_option("--base", r.base, "X,Y,Z[,RX,RY,RZ]: robot base in world, mm, rotation vector in rad");
  sub.add_option("--motion-limit", r.motionLimit, "Push back targets whose least joint motion exceeds this, rad");
  sub.add_option("--motion-candidates", r.candidates, "Targets tried from the top of the open list before a transit")
      ->default_val(8);
  sub.add_option("--joint-weights", r.weights, "W1,...,W6: weights of the joint motion cost sum w_j |dq_j| (default 1 each)");
  sub.add_option("--tool-offset", r.toolOffset, "Tri-laser TCP distance along the flange z axis, mm")->default_val(100.0);
  sub.add_option("--retract", r.retract, "Safe point height above the workspace top, mm")->default_val(100.0);
  sub.add_option("--joint-acceleration", r.acceleration, "Joint acceleration limit, rad/s^2")->default_val(4.0);
  sub.add_option("--dwell", r.dwell, "Time per measurement, s")->default_val(0.05);
}

std::optional<RobotSimulatedScan> scanMaybeWithRobot(const TriangleMesh& mesh, const SimulatedScanOptions& o,
                                                     const RobotArgs& r, SimulatedScan& s) {
  if (r.robot.empty()) {
    if (!r.base.empty() || r.motionLimit) throw ParameterError("--base / --motion-limit need --robot ur10e");
    s = simulateScan(mesh, o);
    return std::nullopt;
  }
  if (r.robot != "ur10e") throw ParameterError("--robot: unknown robot '" + r.robot + "' (expected ur10e)");
  if (r.base.empty()) throw ParameterError("--robot needs --base X,Y,Z[,RX,RY,RZ]");
  if (!(r.toolOffset >= 0.0 && r.toolOffset <= 1000.0)) throw ParameterError("--tool-offset must be in [0, 1000] mm");
  Ur10eOptions robot;
  robot.base = parsePose(r.base, "--base");
  robot.tool.translation().z() = r.toolOffset;
  MotionOptions motion;
  if (r.motionLimit) motion.motionLimit = *r.motionLimit;
  motion.candidates = r.candidates;
  if (!r.weights.empty()) motion.weights = parseJointVector(r.weights, "--joint-weights");
  motion.retractHeight = r.retract;
  motion.acceleration.setConstant(r.acceleration);
  motion.dwell = r.dwell;
  return simulateRobotScan(mesh, o, robot, motion, s);
}

void addRobotOutputs(const StagedFolder& folder, const RobotSimulatedScan& r, const RobotArgs& a,
                     nlohmann::json& metrics, nlohmann::json& run) {
  writeJointsCsv(folder.file("joints.csv"), r.robot);
  writeRoboDkCsv(folder.file("path_robodk.csv"), r.robot);
  const RobotScanReport& rr = r.robot;
  std::vector<double> travel(rr.travel.data(), rr.travel.data() + 6);
  metrics["robot"] = {
      {"start_reachable", rr.startReachable},
      {"reachable", rr.reachable},
      {"unreachable", rr.unreachable.size()},
      {"unreachable_area_mm2", r.unreachableArea},
      {"unreachable_samples", r.unreachableSamples},
      {"push_backs", rr.pushBacks},
      {"push_back_picks", rr.pushBackPicks},
      {"transits", rr.transits},
      {"transits_without_safe_point", rr.transitsWithoutSafePoint},
      {"unwinds", rr.unwinds},
      {"joint_travel_rad", travel},
      {"joint_travel_total_rad", rr.travel.sum()},
      {"motion_time_s", rr.motionSeconds},
      {"dwell_time_s", rr.dwellSeconds},
      {"scan_time_s", rr.totalSeconds()},
  };
  run["robot"] = {{"model", a.robot},
                  {"base", a.base},
                  {"motion_limit_rad", a.motionLimit ? nlohmann::json(*a.motionLimit) : nlohmann::json()},
                  {"motion_candidates", a.candidates},
                  {"joint_weights", a.weights.empty() ? std::string("1,1,1,1,1,1") : a.weights},
                  {"tool_offset_mm", a.toolOffset},
                  {"retract_mm", a.retract},
                  {"joint_acceleration_rad_s2", a.acceleration},
                  {"dwell_s", a.dwell}};
}
// --- end of the robot block -----------------------------------------------------------------------

struct ScanArgs {
  RobotArgs robot;
  MeshSource mesh;
  double step = 3.0;
  std::optional<double> kappa, leaf;
  std::string start, startNormal, reach;
  double reachMargin = 50.0;
  double beamRadius = 5.0, noise = 0.01;
  std::uint64_t seed = 1, gtSeed = 1;
  std::size_t samples = 0, budget = 0;
  std::string rule = "consuming", memory = "hash", out;
  bool quiet = false;
  bool autoLeaf = false;
  bool online = false;
  bool memoryGiven = false;  // --memory was on the command line
};

Aabb parseBox(const std::string& text) {
  const std::vector<double> v = parseNumbers(text, "--reach (MINX,MINY,MINZ,MAXX,MAXY,MAXZ)", 6);
  Aabb box{Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5])};
  if (box.empty()) throw ParameterError("--reach: the box is empty (a MIN exceeds its MAX)");
  return box;
}

void run(const ScanArgs& a) {
  if (a.quiet) setQuiet(true);
  SimulatedScanOptions o;
  o.step = a.step;
  o.kappa = a.kappa;
  o.leafWidth = a.leaf;
  o.autoLeaf = a.autoLeaf;
  o.online = a.online;
  if (a.online && a.memoryGiven)
    throw ParameterError("--memory does not apply to --online, which always uses the proximity memory");
  if (!a.start.empty()) o.start = parseVec3(a.start, "--start");
  if (!a.startNormal.empty()) o.startNormal = parseVec3(a.startNormal, "--start-normal");
  if (!a.reach.empty()) o.reach = parseBox(a.reach);
  o.reachMargin = a.reachMargin;
  o.rule = parseAliasRule(a.rule);
  o.memory = parseMemoryBackend(a.memory);
  o.probeBudget = a.budget;
  o.sensor.beamRadius = a.beamRadius;
  o.sensor.noiseSigma = a.noise;
  o.sensor.seed = a.seed;
  o.coverage.samples = a.samples;
  o.coverage.seed = a.gtSeed;
  o.progress = [](const ScanProgress& p) {
    progress("scan: " + std::to_string(p.probes) + " probes, " + std::to_string(p.points) + " points, " +
             std::to_string(p.open) + " open");
  };

  StagedFolder folder(a.out);  // checks --out before the work starts
  const TriangleMesh mesh = a.mesh.load();
  progress("scan: " + a.mesh.describe() + ": " + std::to_string(mesh.faces.size()) + " faces");
  SimulatedScan s;
  const std::optional<RobotSimulatedScan> robot = scanMaybeWithRobot(mesh, o, a.robot, s);

  writePointCloudPly(folder.file("points.ply"), s.scan.points, s.scan.normals);
  writePathCsv(folder.file("path.csv"), s.scan);
  writePathPly(folder.file("path.ply"), s.scan);

  nlohmann::json metrics = toJson(s.coverage);
  metrics["step_mm"] = a.step;
  metrics["leaf_width_mm"] = s.leafWidth;
  metrics["probes"] = s.path.probes;
  metrics["boundary_probes"] = s.path.boundaryProbes;
  metrics["hypotheses"] = s.scan.hypotheses;
  metrics["aliased"] = s.scan.aliased;
  metrics["outside_workspace"] = s.scan.outsideWorkspace;
  metrics["occupied_leaves"] = s.scan.occupiedLeaves;
  metrics["budget_exhausted"] = s.scan.budgetExhausted;
  const OnlineCurvatureSummary measured = summarize(s.scan.stepCurvature);
  metrics["measured_curvature_per_mm"] = {
      {"max_abs", measured.maxAbs}, {"q99_abs", measured.q99Abs}, {"median_abs", measured.medianAbs}};
  metrics["path_length_mm"] = s.path.pathLength;
  metrics["rearrangements"] = s.path.rearrangements;
  metrics["rearrangement_length_mm"] = s.path.rearrangementLength;
  nlohmann::json robotRun;
  if (robot) addRobotOutputs(folder, *robot, a.robot, metrics, robotRun);
  writeText(folder.file("metrics.json"), metrics.dump(2) + "\n");

  // run.json: everything needed to rerun. Wall times live here (not in metrics.json) so that the same
  // inputs and seed give byte-identical data files and metrics.
  nlohmann::json run;
  run["command_line"] = commandLine();
  run["mesh"] = a.mesh.describe();
  run["mesh_faces"] = mesh.faces.size();
  run["configuration"] = {
      {"step_mm", a.step},
      {"kappa_per_mm", s.kappa ? nlohmann::json(*s.kappa) : nlohmann::json()},
      {"leaf_width_mm", s.leafWidth},
      {"leaf_width_source", s.leafSource},
      {"online", a.online},
      {"start_point", toJson(s.start.point)},
      {"start_normal", toJson(s.start.normal)},
      {"workspace_min", toJson(s.workspace.min)},
      {"workspace_max", toJson(s.workspace.max)},
      {"alias_rule", a.rule},
      {"memory", toString(s.memory)},
      {"probe_budget", a.budget},
      {"beam_radius_mm", a.beamRadius},
      {"standoff_mm", o.sensor.standoff},
      {"range_mm", {o.sensor.minRange, o.sensor.maxRange}},
      {"noise_sigma_mm", a.noise},
      {"seed", a.seed},
      {"ground_truth_seed", a.gtSeed},
      {"ground_truth_samples", s.coverage.samples},
  };
  if (robot) run["robot"] = robotRun["robot"];
  run["versions"] = versionsJson();
  run["timing_s"] = {{"scan", s.scanSeconds}, {"evaluate", s.evalSeconds}};
  writeText(folder.file("run.json"), run.dump(2) + "\n");
  folder.commit();

  char line[256];
  std::snprintf(line, sizeof line, "points %zu  coverage %.4f%%  gap %.2f mm  over-sampling %.2f  probes %zu  %.2f s",
                s.scan.points.size(), 100.0 * s.coverage.coverage, s.coverage.largestGap, s.coverage.overSampling,
                s.path.probes, s.scanSeconds);
  progress(std::string("scan: ") + line);
  std::cout << metrics.dump() << "\n";
}

const CommandRegistration kScan{
    "scan", "Simulate a CSFA scan of a mesh with the tri-laser and write points, path and metrics",
    [](CLI::App& sub) {
      auto a = std::make_shared<ScanArgs>();
      a->mesh.addOptions(sub);
      addRobotOptions(sub, a->robot);
      sub.add_option("--step", a->step, "Step d between neighbouring positions, mm")->default_val(3.0);
      sub.add_option("--kappa", a->kappa, "Maximum principal curvature of the part, 1/mm (sets the leaf by Eq. 3)");
      sub.add_option("--leaf", a->leaf, "Octree leaf width w, mm (overrides --kappa)");
      sub.add_flag("--auto-leaf", a->autoLeaf,
                   "Leaf by Eq. 3 from the mesh's curvature (99.5% area quantile of max |k|, CGAL jet fitting)");
      sub.add_flag("--online", a->online,
                   "No curvature input: proximity memory with exclusion radius d/sqrt(2) instead of octree leaves");
      sub.add_option("--start", a->start, "X,Y,Z: where the operator puts the sensor (nearest surface point is used)");
      sub.add_option("--start-normal", a->startNormal, "NX,NY,NZ: sensor side at the start (default: face normal)");
      sub.add_option("--reach", a->reach, "MINX,MINY,MINZ,MAXX,MAXY,MAXZ workspace box, mm");
      sub.add_option("--reach-margin", a->reachMargin, "Default workspace: mesh box grown by this, mm")->default_val(50.0);
      sub.add_option("--beam-radius", a->beamRadius, "Tri-laser beam circle radius, mm")->default_val(5.0);
      sub.add_option("--noise", a->noise, "Range noise sigma, mm")->default_val(0.01);
      sub.add_option("--seed", a->seed, "Sensor noise seed")->default_val(1)->check(CLI::NonNegativeNumber);
      sub.add_option("--gt-seed", a->gtSeed, "Ground-truth sampling seed")->default_val(1)->check(CLI::NonNegativeNumber);
      sub.add_option("--samples", a->samples, "Ground-truth samples (0: 4 per d^2)")->default_val(0)->check(CLI::NonNegativeNumber);
      sub.add_option("--alias-rule", a->rule, "consuming (terminates by construction) or literal (Algorithm 2 as printed)")
          ->default_val("consuming");
      sub.add_option("--probe-budget", a->budget, "Stop after this many probes (0: none; literal: 2e7)")->default_val(0)->check(CLI::NonNegativeNumber);
      sub.add_option("--memory", a->memory, "Visited-memory backend: hash (fast), octree (PCL, the paper's; same answers) or proximity")->default_val("hash");
      sub.add_option("--out", a->out, "Output folder")->required();
      sub.add_flag("--quiet", a->quiet, "No progress on stderr");
      return [a, &sub] {
        a->memoryGiven = sub.count("--memory") > 0;
        run(*a);
      };
    }};

}  // namespace
}  // namespace csfa::cli
