#include "scan_output.h"

#include <cstdio>

#include "command.h"
#include "csfa/io/readings_csv.h"
#include "csfa/io/robot_files.h"
#include "csfa/planner/online_curvature.h"
#include "mesh_source.h"
#include "option_binding.h"

namespace csfa::cli {

namespace {

nlohmann::json robotMetrics(const SimulatedScan& s) {
  const RobotScanReport& rr = *s.robot;
  std::vector<double> travel(rr.travel.data(), rr.travel.data() + 6);
  return {
      {"start_reachable", rr.startReachable},
      {"reachable", rr.reachable},
      {"unreachable", rr.unreachable.size()},
      {"unreachable_area_mm2", s.unreachableArea},
      {"unreachable_samples", s.unreachableSamples},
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
}

}  // namespace

nlohmann::json metricsJson(const SimulatedScan& s, double step, bool groundTruth) {
  nlohmann::json metrics =
      groundTruth ? toJson(s.coverage) : nlohmann::json{{"points", s.scan.points.size()}};
  metrics["step_mm"] = step;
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
  if (s.robot) metrics["robot"] = robotMetrics(s);
  const auto stats = [](const ErrorStats& e) {
    return nlohmann::json{{"mean", e.mean}, {"p99", e.p99}, {"max", e.max}, {"count", e.count}};
  };
  if (groundTruth && s.accuracy) {
    metrics["point_error_mm"] = stats(s.accuracy->pointErrorMm);
    metrics["normal_error_deg"] = stats(s.accuracy->normalErrorDeg);
  }
  metrics["sensor"] = {{"readings_rejected", s.rejectedReadings},
                       {"readings_remeasured", s.remeasuredReadings},
                       {"extra_moves", s.sensorMoves},
                       {"extra_moves_mm", s.sensorMovesLength}};
  return metrics;
}

nlohmann::json runJson(SimulatedScanOptions o, const SimulatedScan& s, const std::string& mesh) {
  nlohmann::json run;
  run["command_line"] = commandLine();
  run["mesh"] = mesh;
  nlohmann::json options = nlohmann::json::object();
  describeFields(o, OptionsJson(options));
  describeFields(o.robot, OptionsJson(options));
  run["options"] = options;
  run["configuration"] = {
      {"step_mm", o.step},
      {"kappa_per_mm", s.kappa ? nlohmann::json(*s.kappa) : nlohmann::json()},
      {"leaf_width_mm", s.leafWidth},
      {"leaf_width_source", s.leafSource},
      {"memory", toString(s.memory)},
      {"start_point", toJson(s.start.point)},
      {"start_normal", toJson(s.start.normal)},
      {"workspace_min", toJson(s.workspace.min)},
      {"workspace_max", toJson(s.workspace.max)},
      {"sensor", toString(o.sensor.spec)},
      {"sensor_description", describe(o.sensor.spec.kind, o.sensor.beams)},
      {"standoff_mm", o.sensor.beams.standoff},
      {"range_mm", {o.sensor.beams.minRange, o.sensor.beams.maxRange}},
      {"ground_truth_samples", s.coverage.samples},
  };
  if (o.sensor.robust) {
    const RobustOptions t = robustThresholds(o.sensor);
    run["configuration"]["robust_thresholds"] = {{"max_normal_deviation_deg", t.maxNormalDeviationDeg},
                                                 {"max_residual_mm", t.maxResidual},
                                                 {"remeasure_no_data", t.remeasureNoData}};
  }
  run["versions"] = versionsJson();
  run["timing_s"] = {{"scan", s.scanSeconds}, {"evaluate", s.evalSeconds}};
  return run;
}

nlohmann::json writeScanFiles(const StagedFolder& folder, const SimulatedScan& s, double step,
                              bool groundTruth, bool readings, PlyFormat format) {
  writePointCloudPly(folder.file("points.ply"), s.scan.points, s.scan.normals, format);
  writePathCsv(folder.file("path.csv"), s.scan);
  writePathPly(folder.file("path.ply"), s.scan, format);
  if (readings) writeReadingsCsv(folder.file("readings.csv"), s.readings);
  if (s.robot) {
    writeJointsCsv(folder.file("joints.csv"), *s.robot);
    writeRoboDkCsv(folder.file("path_robodk.csv"), *s.robot);
  }
  const nlohmann::json metrics = metricsJson(s, step, groundTruth);
  writeText(folder.file("metrics.json"), metrics.dump(2) + "\n");
  return metrics;
}

void reportScan(const SimulatedScan& s, bool groundTruth) {
  char line[256];
  if (groundTruth)
    std::snprintf(line, sizeof line,
                  "points %zu  coverage %.4f%%  gap %.2f mm  over-sampling %.2f  probes %zu  %.2f s",
                  s.scan.points.size(), 100.0 * s.coverage.coverage, s.coverage.largestGap,
                  s.coverage.overSampling, s.path.probes, s.scanSeconds);
  else
    std::snprintf(line, sizeof line, "points %zu  probes %zu  boundary probes %zu  %.2f s",
                  s.scan.points.size(), s.path.probes, s.path.boundaryProbes, s.scanSeconds);
  progress(std::string("scan: ") + line);
}

}  // namespace csfa::cli
