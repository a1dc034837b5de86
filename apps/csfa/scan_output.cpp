#include "scan_output.h"

#include <cstdio>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <future>

#include "command.h"
#include "csfa/io/readings_csv.h"
#include "csfa/io/robot_files.h"
#include "mesh_source.h"
#include "option_binding.h"
#include "scan_metrics.h"

namespace csfa::cli {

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

namespace {
// Hands the heap's free pages back to the system (glibc keeps small freed blocks, such as the scan's
// planner state, in its heap), so the evaluation's large arrays do not come on top of them in the peak
// resident set.
void returnFreedMemory() {
#ifdef __GLIBC__
  ::malloc_trim(0);
#endif
}

// The data files that need no evaluation: points, path, readings and the robot's joints.
void writeDataFiles(const StagedFolder& folder, const SimulatedScan& s, bool readings, PlyFormat format,
                    bool pathCsv) {
  writePointCloudPly(folder.file("points.ply"), s.scan.points, s.scan.normals, format);
  if (pathCsv) writePathCsv(folder.file("path.csv"), s.scan);
  writePathPly(folder.file("path.ply"), s.scan, format);
  if (readings) writeReadingsCsv(folder.file("readings.csv"), s.readings);
  if (s.robot) {
    writeJointsCsv(folder.file("joints.csv"), *s.robot);
    writeRoboDkCsv(folder.file("path_robodk.csv"), *s.robot);
  }
}
}  // namespace

nlohmann::json writeScanFiles(const StagedFolder& folder, const SimulatedScan& s, double step,
                              bool groundTruth, bool readings, PlyFormat format, bool pathCsv) {
  writeDataFiles(folder, s, readings, format, pathCsv);
  const nlohmann::json metrics = metricsJson(s, step, groundTruth);
  writeText(folder.file("metrics.json"), metrics.dump(2) + "\n");
  return metrics;
}

nlohmann::json evaluateWhileWriting(const StagedFolder& folder, const TriangleMesh& mesh,
                                    const SimulatedScanOptions& o, SimulatedScan& s, PlyFormat format,
                                    BesideScan* beside) {
  if (!o.evaluate) return writeScanFiles(folder, s, o.step, false, o.record, format, !beside);
  // The writer reads s.scan, s.readings and the robot's moves and targets; the evaluation writes
  // s.coverage, s.accuracy, the unreachable area and the robot's collision truth: no field is shared.
  // The future is waited for also when the evaluation throws (its destructor joins).
  std::optional<AccuracyReport> accuracy = beside ? beside->takeAccuracy(s.scan) : std::nullopt;
  returnFreedMemory();  // the planner's and the accuracy's, before the coverage's arrays
  std::future<void> files =
      std::async(std::launch::async, [&] { writeDataFiles(folder, s, o.record, format, !beside); });
  evaluateScan(mesh, o, s, accuracy);
  files.get();
  const nlohmann::json metrics = metricsJson(s, o.step, true);
  writeText(folder.file("metrics.json"), metrics.dump(2) + "\n");
  return metrics;
}

void streamInto(SimulatedScanOptions& o, const StagedFolder& folder, const ScanFileOptions& files) {
  o.stream = {files.streamAbove, files.streamAbove != 0 ? folder.file("").string() : std::string()};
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
  // The true collisions, when the robot's moves were checked against the mesh.
  if (s.robot && s.robot->truth) {
    const ScanCollisions& t = *s.robot->truth;
    std::snprintf(line, sizeof line,
                  "robot: %zu of %zu moves touch the part, %zu readings taken in contact, coverage at "
                  "clear poses %.4f%%, min clearance %.1f mm",
                  t.collisions, s.robot->moves.size(), t.measuringContacts, 100.0 * t.clearCoverage,
                  t.minClearance);
    progress(std::string("scan: ") + line);
  }
}

}  // namespace csfa::cli
