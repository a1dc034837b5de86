// csfa replay: re-runs the planner against a logged scan (readings.csv from `csfa scan --record`, from
// `csfa serve`, or from real hardware) with no mesh and no sensor. With the options the log was
// recorded with, points.ply and path.csv come out byte-identical to the original scan's; with --mesh
// (or --piece) the ground-truth metrics are computed too.
#include <iostream>

#include "command.h"
#include "csfa/io/interrupt.h"
#include "csfa/io/readings_csv.h"
#include "csfa/scan/record_replay.h"
#include "csfa/scan/simulated_scan.h"
#include "mesh_source.h"
#include "option_binding.h"
#include "scan_output.h"

namespace csfa::cli {
namespace {

struct ReplayCommand {
  ScanFileOptions files;
  SimulatedScanOptions options;  // the planner's and the robot's fields are bound
  ReplayOptions replay;
  MeshSource mesh;
  std::string readings, out;
  bool quiet = false;
};

void run(ReplayCommand& c) {
  if (c.quiet) setQuiet(true);
  SimulatedScanOptions& o = c.options;
  o.record = true;  // the replay's own log, readings.csv, must equal the input's
  StagedFolder folder(c.out, kScanFolderFiles);
  folder.reads(c.readings, "--readings");
  std::vector<ReadingRecord> log = readReadingsCsv(c.readings);
  const bool withMesh = !c.mesh.file.empty() || !c.mesh.piece.empty();
  std::optional<TriangleMesh> mesh;
  if (withMesh) mesh = c.mesh.load(o.step);
  o.evaluate = withMesh;
  const ResolvedPlanner resolved = resolvePlanner(o, mesh ? &*mesh : nullptr);

  // The start is the logged placement: line 0 of the log, at stand-off along its direction.
  const SensorPose& first = log.front().pose;
  const Eigen::Vector3d axis = first.axis.normalized();
  const Hypothesis start{first.origin + c.replay.standoff * axis, -axis, -1};
  const std::size_t logged = log.size();
  ReplaySensor sensor(std::move(log), c.replay);
  o.cancel = &interruptRequested();  // Ctrl-C / SIGTERM: the drive loop stops before the next probe
  streamInto(o, folder, c.files);
  SimulatedScan s = scanWith(sensor, start, o, resolved);
  if (s.cancelled) throwIfInterrupted();  // unwinds: nothing is published
  if (sensor.used() < logged)
    progress("replay: warning: the planner finished after " + std::to_string(sensor.used()) +
             " of the log's " + std::to_string(logged) + " readings");
  if (mesh) evaluateScan(*mesh, o, s);

  const nlohmann::json metrics = writeScanFiles(folder, s, o.step, withMesh, true, c.files.format);
  nlohmann::json run = runJson(o, s, withMesh ? c.mesh.describe() : std::string());
  describeFields(c.files, OptionsJson(run["options"]));
  run["readings"] = c.readings;
  writeText(folder.file("run.json"), run.dump(2) + "\n");
  folder.commit();
  reportScan(s, withMesh);
  std::cout << metrics.dump() << "\n";
}

const CommandRegistration kReplay{
    "replay", "Re-run the planner against a logged scan (readings.csv) with no mesh; --mesh adds metrics",
    [](CLI::App& sub) {
      auto c = std::make_shared<ReplayCommand>();
      auto binder = std::make_shared<OptionBinder>(sub);
      sub.add_option("--readings", c->readings, "The sensor log, readings.csv")->required();
      c->mesh.addOptions(sub);
      describeFields(static_cast<PlannerSetup&>(c->options), *binder);
      describeFields(c->options.robot, *binder);
      describeFields(c->files, *binder);
      (*binder)("standoff", c->replay.standoff, "Stand-off of the sensor the log was recorded with, mm");
      sub.add_option("--out", c->out, "Output folder")->required();
      sub.add_flag("--quiet", c->quiet, "No progress on stderr");
      return [c, binder] {
        binder->apply();
        run(*c);
      };
    }};

}  // namespace
}  // namespace csfa::cli
