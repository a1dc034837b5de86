// Sensor models and faults (beyond the paper, which claims CSFA "can be applied with any limited-aperture
// sensor" and names the 30 +- 5 mm window as the practical limit): sensor x fault level x piece.
//
// What it does, with the online mode (no curvature input), d = 3 mm, seed 1:
//   table 1  every sensor (trilaser, array:4, line:10, point) x {fault-free; the combined fault set of
//            1 deg misalignment, 1 % dropout, 0.5 % outliers, 0.05 mm noise, with and without robust
//            measurement} x every smooth test piece: coverage, over-sampling, point and normal error
//            (mean, p99), rejected and re-measured readings, sensor readings (probes, counting the point
//            sensor's three positions) and path length.
//   table 2  per sensor and curved piece (bowl, sphere, pipe), coverage against the step, and the
//            largest step still covered (>= 99 %) against the range-window prediction: a step d on a
//            surface of curvature kappa leaves the tangent plane by kappa d^2 / 2, which must stay
//            within the window's half-width (maxRange - standoff = 5 mm), so d_max = sqrt(2 * 5 / kappa).
// Inputs: none (generated pieces). Outputs in --out (default experiments-out/sensors): sensor_faults.csv,
// sensor_steps.csv. Scans run in parallel (TBB); results are identical to a serial run.
// Command (from the build folder, a few minutes on two cores):
//   ./experiments/sensor_study --out ../notebooks-exports/sensors
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "csfa/io/scan_files.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/sweep.h"
#include "known_pieces.h"

namespace {

struct FaultLevel {
  std::string name;
  bool faults = false, robust = false;
};

csfa::SimulatedScanOptions options(const std::string& sensor, const FaultLevel& level, double step) {
  csfa::SimulatedScanOptions o;
  o.step = step;
  o.online = true;
  o.sensor.spec = csfa::parseSensorSpec(sensor);
  if (level.faults) {
    o.sensor.beams.faults.misalignDeg = 1.0;
    o.sensor.beams.faults.dropout = 0.01;
    o.sensor.beams.faults.outliers = 0.005;
    o.sensor.beams.noiseSigma = 0.05;
  }
  o.sensor.robust = level.robust;
  return o;
}

std::string f6(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6f", v);
  return b;
}

std::string faultTable(const std::vector<std::string>& sensors, const std::vector<std::string>& pieces,
                       std::map<std::string, csfa::TriangleMesh>& meshes) {
  const std::vector<FaultLevel> levels = {
      {"none", false, false}, {"faults", true, false}, {"faults+robust", true, true}};
  std::vector<csfa::SweepCase> cases;
  std::vector<std::string> labels;
  for (const std::string& piece : pieces)
    for (const std::string& sensor : sensors)
      for (const FaultLevel& level : levels) {
        cases.push_back({&meshes.at(piece), options(sensor, level, 3.0)});
        labels.push_back(piece + ',' + sensor + ',' + level.name);
      }
  const std::vector<csfa::SimulatedScan> runs = csfa::sweep(cases);
  std::ostringstream t;
  t << "piece,sensor,faults,coverage,over_sampling,point_error_mean_mm,point_error_p99_mm,normal_error_mean_"
       "deg,"
       "normal_error_p99_deg,rejected,remeasured,sensor_readings,path_length_mm\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const csfa::SimulatedScan& s = runs[i];
    t << labels[i] << ',' << f6(s.coverage.coverage) << ',' << f6(s.coverage.overSampling) << ','
      << f6(s.accuracy->pointErrorMm.mean) << ',' << f6(s.accuracy->pointErrorMm.p99) << ','
      << f6(s.accuracy->normalErrorDeg.mean) << ',' << f6(s.accuracy->normalErrorDeg.p99) << ','
      << s.rejectedReadings << ',' << s.remeasuredReadings << ',' << s.path.probes << ','
      << f6(s.path.pathLength) << '\n';
  }
  return t.str();
}

std::string stepTable(const std::vector<std::string>& sensors,
                      std::map<std::string, csfa::TriangleMesh>& meshes) {
  const std::vector<std::string> curved = {"bowl", "sphere", "pipe_with_hole"};
  const std::vector<double> steps = {3, 10, 20, 30, 40, 50, 60};
  std::vector<csfa::SweepCase> cases;
  for (const std::string& piece : curved)
    for (const std::string& sensor : sensors)
      for (const double d : steps) cases.push_back({&meshes.at(piece), options(sensor, {"none"}, d)});
  const std::vector<csfa::SimulatedScan> runs = csfa::sweep(cases);
  std::ostringstream t;
  t << "piece,sensor,kappa_per_mm,predicted_max_step_mm,step_mm,coverage,largest_gap_mm,points\n";
  std::size_t i = 0;
  for (const std::string& piece : curved) {
    const double kappa = csfa::meshes::pieceInfo(piece).kappaMax;
    const double predicted = std::sqrt(2.0 * 5.0 / kappa);
    for (const std::string& sensor : sensors)
      for (const double d : steps) {
        const csfa::SimulatedScan& s = runs[i++];
        t << piece << ',' << sensor << ',' << f6(kappa) << ',' << f6(predicted) << ',' << d << ','
          << f6(s.coverage.coverage) << ',' << f6(s.coverage.largestGap) << ',' << s.coverage.points << '\n';
      }
  }
  return t.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Sensor models and faults: coverage, accuracy and the range-window limit"};
  std::string out = "experiments-out/sensors";
  std::vector<std::string> sensors = {"trilaser", "array:4", "line:10", "point"};
  std::vector<std::string> pieces = {"flat_plate", "plate_with_voids",       "plate_with_cutout",
                                     "aerofoil",   "pipe_with_hole",         "sphere",
                                     "bowl",       "doubly_curved_aerofoil", "saddle"};
  app.add_option("--out", out, "Output folder")->default_val(out);
  app.add_option("--sensors", sensors, "Sensors")->delimiter(',');
  app.add_option("--pieces", pieces, "Smooth test pieces for table 1")->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  if (!csfa::experiments::knownPieces(pieces, "sensor_study")) return 2;
  try {
    std::map<std::string, csfa::TriangleMesh> meshes;
    for (const csfa::meshes::PieceInfo& p : csfa::meshes::pieces())
      meshes.emplace(p.name, csfa::meshes::makePiece(p.name));
    std::filesystem::create_directories(out);
    const std::string faults = faultTable(sensors, pieces, meshes);
    csfa::writeText(std::filesystem::path(out) / "sensor_faults.csv", faults);
    const std::string steps = stepTable(sensors, meshes);
    csfa::writeText(std::filesystem::path(out) / "sensor_steps.csv", steps);
    std::cout << faults << '\n' << steps;
  } catch (const std::exception& e) {
    std::cerr << "sensor_study: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
