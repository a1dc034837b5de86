// csfa serve: the planner as a process a robot controller talks to (JSON Lines over stdin/stdout, or
// over TCP with --listen HOST:PORT); the protocol is in csfa/scan/serve_session.h and the README. No
// mesh: the controller's sensor answers every target. At "done" the output folder holds the same
// files as a scan (without ground-truth metrics), readings.csv included, so the scan replays offline.
#include <unistd.h>

#include <iostream>

#include "command.h"
#include "csfa/io/interrupt.h"
#include "csfa/scan/serve_session.h"
#include "csfa/scan/simulated_scan.h"
#include "option_binding.h"
#include "scan_output.h"

namespace csfa::cli {
namespace {

struct ServeCommand {
  ScanFileOptions files;
  SimulatedScanOptions options;  // the planner's and the robot's fields, and the start
  ReplayOptions sensor;          // the controller's sensor stand-off
  std::string listen, out;
  bool quiet = false;
};

void serve(ServeCommand& c, LineChannel& channel, StagedFolder& folder) {
  SimulatedScanOptions& o = c.options;
  ServeSession session(channel, c.sensor.standoff);
  std::unique_ptr<ServeRobot> robot;
  if (o.robot.enabled())
    robot = std::make_unique<ServeRobot>(ur10eOptions(o.robot), o.robot.motion.home, session);
  const ResolvedPlanner resolved = resolvePlanner(o, nullptr);
  const Hypothesis start{*o.start, o.startNormal->normalized(), -1};
  o.cancel = &interruptRequested();  // Ctrl-C / SIGTERM: the drive loop stops before the next probe
  streamInto(o, folder, c.files);
  SimulatedScan s = scanWith(session, start, o, resolved, robot.get());
  if (s.cancelled) throwIfInterrupted();  // unwinds: nothing is published
  const nlohmann::json metrics = writeScanFiles(folder, s, o.step, false, true, c.files.format);
  nlohmann::json run = runJson(o, s, std::string());
  describeFields(c.files, OptionsJson(run["options"]));
  writeText(folder.file("run.json"), run.dump(2) + "\n");
  folder.commit();
  reportScan(s, false);
  nlohmann::json summary = metrics;
  summary["out"] = c.out;
  summary["client_errors"] = session.errorsSent();
  session.sendDone(summary.dump());
}

void run(ServeCommand& c) {
  if (c.quiet) setQuiet(true);
  SimulatedScanOptions& o = c.options;
  o.record = true;
  o.evaluate = false;
  if (!o.start) throw ParameterError("start", "is required: X,Y,Z, the first placement on the part");
  if (!o.startNormal || !(o.startNormal->norm() > 0.0))
    throw ParameterError("start_normal", "is required: NX,NY,NZ, non-zero, the sensor side at the start");
  validate(o.robot);
  resolvePlanner(o, nullptr);                    // bad options fail before anyone connects
  StagedFolder folder(c.out, kScanFolderFiles);  // and so does an unusable --out
  if (c.listen.empty()) {
    auto channel = makeFdChannel(STDIN_FILENO, STDOUT_FILENO);
    serve(c, *channel, folder);
    return;
  }
  // Printed even with --quiet: with port 0 the client needs it to connect.
  auto channel =
      acceptTcp(c.listen, [](int port) { std::cerr << "serve: listening on port " << port << std::endl; });
  serve(c, *channel, folder);
}

const CommandRegistration kServe{
    "serve", "Run the planner for a real (or remote) sensor and robot: JSON Lines over stdin/stdout or TCP",
    [](CLI::App& sub) {
      auto c = std::make_shared<ServeCommand>();
      auto binder = std::make_shared<OptionBinder>(sub);
      describeFields(static_cast<PlannerSetup&>(c->options), *binder);
      (*binder)("start", c->options.start, "X,Y,Z: the first placement on the part, mm (required)");
      (*binder)("start_normal", c->options.startNormal, "NX,NY,NZ: the sensor side at the start (required)");
      describeFields(c->options.robot, *binder);
      describeFields(c->files, *binder);
      (*binder)("standoff", c->sensor.standoff,
                "The sensor's stand-off: targets are this far from the surface, mm");
      (*binder)("listen", c->listen,
                "HOST:PORT: serve one TCP connection instead of stdin/stdout (port 0: any)");
      sub.add_option("--out", c->out, "Output folder")->required();
      sub.add_flag("--quiet", c->quiet, "No progress on stderr");
      return [c, binder] {
        binder->apply();
        run(*c);
      };
    }};

}  // namespace
}  // namespace csfa::cli
