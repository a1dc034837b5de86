// csfa scan: one simulated CSFA scan of a mesh, written to an output folder (DESIGN.md "Data flow").
// Every scan option is a field of SimulatedScanOptions, RobotSetup or ScanFileOptions, bound through
// describeFields.
#include <iostream>

#include "command.h"
#include "csfa/io/interrupt.h"
#include "csfa/io/scan_files.h"
#include "csfa/scan/simulated_scan.h"
#include "mesh_source.h"
#include "option_binding.h"
#include "scan_output.h"

namespace csfa::cli {
namespace {

struct ScanCommand {
  SimulatedScanOptions options;
  ScanFileOptions files;
  MeshSource mesh;
  std::string out;
  bool quiet = false;
};

void run(ScanCommand& c) {
  if (c.quiet) setQuiet(true);
  SimulatedScanOptions& o = c.options;
  o.progress = [](const ScanProgress& p) {
    progress("scan: " + std::to_string(p.probes) + " probes, " + std::to_string(p.points) + " points, " +
             std::to_string(p.open) + " open");
  };
  StagedFolder folder(c.out);  // checks --out before the work starts
  const TriangleMesh mesh = c.mesh.load();
  progress("scan: " + c.mesh.describe() + ": " + std::to_string(mesh.faces.size()) + " faces");
  o.cancel = &interruptRequested();  // Ctrl-C / SIGTERM: the drive loop stops before the next probe
  const SimulatedScan s = simulateScan(mesh, o);
  if (s.cancelled) throwIfInterrupted();  // unwinds: nothing is published

  const nlohmann::json metrics = writeScanFiles(folder, s, o.step, o.evaluate, o.record, c.files.format);
  nlohmann::json run = runJson(o, s, c.mesh.describe());
  describeFields(c.files, OptionsJson(run["options"]));
  run["mesh_faces"] = mesh.faces.size();
  writeText(folder.file("run.json"), run.dump(2) + "\n");
  folder.commit();
  reportScan(s, o.evaluate);
  if (s.robot && !s.robot->startReachable)  // shown even with --quiet: the folder holds no points
    std::cerr
        << "csfa: warning: the start pose is out of the robot's reach (--base, --joint-min/--joint-max): "
           "nothing was scanned\n";
  std::cout << metrics.dump() << "\n";
}

const CommandRegistration kScan{
    "scan", "Simulate a CSFA scan of a mesh with the tri-laser and write points, path and metrics",
    [](CLI::App& sub) {
      auto c = std::make_shared<ScanCommand>();
      auto binder = std::make_shared<OptionBinder>(sub);
      c->mesh.addOptions(sub);
      describeFields(c->options, *binder);
      describeFields(c->options.robot, *binder);
      describeFields(c->files, *binder);
      sub.add_flag(
          "--record", c->options.record,
          "Also write readings.csv: every sensor reading (pose, result, point, normal), for csfa replay");
      sub.add_option("--out", c->out, "Output folder")->required();
      sub.add_flag("--quiet", c->quiet, "No progress on stderr");
      return [c, binder] {
        binder->apply();
        run(*c);
      };
    }};

}  // namespace
}  // namespace csfa::cli
