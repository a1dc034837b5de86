// csfa scan: one simulated CSFA scan of a mesh, written to an output folder (DESIGN.md "Data flow").
#include <chrono>
#include <cstdio>
#include <iostream>

#include "command.h"
#include "csfa/error.h"
#include "csfa/io/scan_files.h"
#include "csfa/scan/simulated_scan.h"
#include "mesh_source.h"

namespace csfa::cli {
namespace {

struct ScanArgs {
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
};

Aabb parseBox(const std::string& text) {
  const auto comma = text.find(',', text.find(',', text.find(',') + 1) + 1);
  if (comma == std::string::npos) throw ParameterError("--reach: expected MINX,MINY,MINZ,MAXX,MAXY,MAXZ");
  Aabb box{parseVec3(text.substr(0, comma), "--reach"), parseVec3(text.substr(comma + 1), "--reach")};
  if (box.empty()) throw ParameterError("--reach: the box is empty (a MIN exceeds its MAX)");
  return box;
}

void run(const ScanArgs& a) {
  if (a.quiet) setQuiet(true);
  SimulatedScanOptions o;
  o.step = a.step;
  o.kappa = a.kappa;
  o.leafWidth = a.leaf;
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
  const SimulatedScan s = simulateScan(mesh, o);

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
  metrics["path_length_mm"] = s.path.pathLength;
  metrics["rearrangements"] = s.path.rearrangements;
  metrics["rearrangement_length_mm"] = s.path.rearrangementLength;
  writeText(folder.file("metrics.json"), metrics.dump(2) + "\n");

  // run.json: everything needed to rerun. Wall times live here (not in metrics.json) so that the same
  // inputs and seed give byte-identical data files and metrics.
  nlohmann::json run;
  run["command_line"] = commandLine();
  run["mesh"] = a.mesh.describe();
  run["mesh_faces"] = mesh.faces.size();
  run["configuration"] = {
      {"step_mm", a.step},
      {"kappa_per_mm", a.kappa ? nlohmann::json(*a.kappa) : nlohmann::json()},
      {"leaf_width_mm", s.leafWidth},
      {"leaf_width_source", s.leafSource},
      {"start_point", toJson(s.start.point)},
      {"start_normal", toJson(s.start.normal)},
      {"workspace_min", toJson(s.workspace.min)},
      {"workspace_max", toJson(s.workspace.max)},
      {"alias_rule", a.rule},
      {"memory", a.memory},
      {"probe_budget", a.budget},
      {"beam_radius_mm", a.beamRadius},
      {"standoff_mm", o.sensor.standoff},
      {"range_mm", {o.sensor.minRange, o.sensor.maxRange}},
      {"noise_sigma_mm", a.noise},
      {"seed", a.seed},
      {"ground_truth_seed", a.gtSeed},
      {"ground_truth_samples", s.coverage.samples},
  };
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
      sub.add_option("--step", a->step, "Step d between neighbouring positions, mm")->default_val(3.0);
      sub.add_option("--kappa", a->kappa, "Maximum principal curvature of the part, 1/mm (sets the leaf by Eq. 3)");
      sub.add_option("--leaf", a->leaf, "Octree leaf width w, mm (overrides --kappa)");
      sub.add_option("--start", a->start, "X,Y,Z: where the operator puts the sensor (nearest surface point is used)");
      sub.add_option("--start-normal", a->startNormal, "NX,NY,NZ: sensor side at the start (default: face normal)");
      sub.add_option("--reach", a->reach, "MINX,MINY,MINZ,MAXX,MAXY,MAXZ workspace box, mm");
      sub.add_option("--reach-margin", a->reachMargin, "Default workspace: mesh box grown by this, mm")->default_val(50.0);
      sub.add_option("--beam-radius", a->beamRadius, "Tri-laser beam circle radius, mm")->default_val(5.0);
      sub.add_option("--noise", a->noise, "Range noise sigma, mm")->default_val(0.01);
      sub.add_option("--seed", a->seed, "Sensor noise seed")->default_val(1);
      sub.add_option("--gt-seed", a->gtSeed, "Ground-truth sampling seed")->default_val(1);
      sub.add_option("--samples", a->samples, "Ground-truth samples (0: 4 per d^2)")->default_val(0);
      sub.add_option("--alias-rule", a->rule, "consuming (terminates by construction) or literal (Algorithm 2 as printed)")
          ->default_val("consuming");
      sub.add_option("--probe-budget", a->budget, "Stop after this many probes (0: none; literal: 2e7)")->default_val(0);
      sub.add_option("--memory", a->memory, "Visited-memory backend: hash (fast) or octree (PCL, the paper's)")->default_val("hash");
      sub.add_option("--out", a->out, "Output folder")->required();
      sub.add_flag("--quiet", a->quiet, "No progress on stderr");
      return [a] { run(*a); };
    }};

}  // namespace
}  // namespace csfa::cli
