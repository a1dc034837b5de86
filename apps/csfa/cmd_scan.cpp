// csfa scan: one simulated CSFA scan of a mesh, written to an output folder (DESIGN.md "Data flow").
// Every scan option is a field of SimulatedScanOptions, RobotSetup, ScanFileOptions or
// CheckpointOptions, bound through describeFields.
//
// Checkpoint and resume (scan/checkpoint.h holds the mechanism):
//  * `--checkpoint-every N` writes a checkpoint every N probes into ".NAME.checkpoint" beside --out
//    (StagedFolder::createCheckpointFolder; a fresh checkpointed run replaces an earlier one). Its run
//    description is this command: the arguments after `scan` and the working folder (re-parsed on
//    resume by the same option binding, so every value is the one typed), every option's value, the
//    mesh as given with a fingerprint of its vertices and faces, and csfa's versions.
//  * SIGINT / SIGTERM: the drive loop stops before the next probe, a last checkpoint takes every
//    probe so far, the staging folder goes as always (the earlier --out is untouched), and one line
//    says how to resume. A SIGKILL leaves the last periodic checkpoint. Without --checkpoint-every
//    nothing changes: an interrupted run leaves nothing behind.
//  * `--resume DIR` takes DIR's lock, reads its checkpoint and re-parses the stored arguments; an
//    option given beside --resume must equal the stored one, the mesh must have the stored
//    fingerprint and csfa the stored versions (otherwise one line, exit 2). It replays the logged
//    readings through the same drive loop and continues live; publishing DIR removes the checkpoint.
//    run.json's command_line is the original command; "resumed" records the resuming one.
//  * Tests only: CSFA_TEST_STOP_AFTER_PROBES=K[:int|:term] makes a checkpointed run send itself
//    SIGKILL (default), SIGINT or SIGTERM right after its K-th probe's reading, before that probe's
//    checkpoint: a kill at an exact, repeatable point.
#include <unistd.h>

#include <charconv>
#include <csignal>
#include <cstdlib>
#include <iostream>

#include "command.h"
#include "csfa/io/interrupt.h"
#include "csfa/io/parse.h"
#include "csfa/io/scan_files.h"
#include "csfa/scan/checkpoint.h"
#include "csfa/scan/simulated_scan.h"
#include "mesh_source.h"
#include "option_binding.h"
#include "scan_output.h"

namespace csfa::cli {
namespace {

namespace fs = std::filesystem;

struct ScanCommand {
  SimulatedScanOptions options;
  ScanFileOptions files;
  CheckpointOptions checkpoint;
  MeshSource mesh;
  std::string out;
  std::string resume;
  bool quiet = false;
};

// Binds every option of `c` to `sub`; the binder converts the given values after parsing.
std::shared_ptr<OptionBinder> addOptions(CLI::App& sub, ScanCommand& c) {
  auto binder = std::make_shared<OptionBinder>(sub);
  c.mesh.addOptions(sub);
  describeFields(c.options, *binder);
  describeFields(c.options.robot, *binder);
  describeFields(c.files, *binder);
  describeFields(c.checkpoint, *binder);
  sub.add_flag(
      "--record", c.options.record,
      "Also write readings.csv: every sensor reading (pose, result, point, normal), for csfa replay");
  sub.add_option("--out", c.out, "Output folder (required unless --resume)");
  sub.add_option("--resume", c.resume,
                 "Continue the interrupted scan into DIR from its checkpoint (see --checkpoint-every), with "
                 "the options it was started with");
  sub.add_flag("--quiet", c.quiet, "No progress on stderr");
  return binder;
}

// Every option's value by key, as run.json's "options".
nlohmann::json optionsJson(ScanCommand& c) {
  nlohmann::json j = nlohmann::json::object();
  describeFields(c.options, OptionsJson(j));
  describeFields(c.options.robot, OptionsJson(j));
  describeFields(c.files, OptionsJson(j));
  describeFields(c.checkpoint, OptionsJson(j));
  return j;
}

// FNV-1a 64 over the vertex coordinates and face indices: a resumed scan must see the same mesh.
std::string fingerprint(const TriangleMesh& mesh) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto add = [&h](const void* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
      h = (h ^ static_cast<const unsigned char*>(data)[i]) * 0x100000001b3ULL;
  };
  for (const Eigen::Vector3d& v : mesh.vertices) add(v.data(), 3 * sizeof(double));
  for (const auto& f : mesh.faces) add(f.data(), 3 * sizeof(std::uint32_t));
  return std::to_string(mesh.vertices.size()) + ":" + std::to_string(mesh.faces.size()) + ":" +
         std::to_string(h);
}

// The checkpoint's run description (see the header comment).
nlohmann::json describeRun(ScanCommand& c, const TriangleMesh& mesh) {
  const std::vector<std::string>& line = commandLine();
  const auto scan = std::find(line.begin(), line.end(), "scan");
  return {{"command_line", line},
          {"arguments", std::vector<std::string>(scan == line.end() ? line.end() : scan + 1, line.end())},
          {"cwd", fs::current_path().string()},
          {"options", optionsJson(c)},
          {"record", c.options.record},
          {"mesh", c.mesh.describe()},
          {"mesh_fingerprint", fingerprint(mesh)},
          {"versions", versionsJson()}};
}

// The one line after a signal when a checkpoint was kept (main prints what()).
class InterruptedWithCheckpoint : public Interrupted {
 public:
  InterruptedWithCheckpoint(int signal, std::size_t probes, const std::string& out)
      : Interrupted(signal),
        line_(std::string(signal == SIGTERM ? "interrupted by SIGTERM" : "interrupted by SIGINT") +
              ": stopped; no output written, an earlier --out folder is unchanged; checkpoint of " +
              std::to_string(probes) + " probes kept: continue with csfa scan --resume " + out) {}
  const char* what() const noexcept override { return line_.c_str(); }

 private:
  std::string line_;
};

void installTestStop(ScanCheckpoint& checkpoint) {
  const char* env = std::getenv("CSFA_TEST_STOP_AFTER_PROBES");
  if (!env) return;
  const std::string text(env);
  std::size_t probes = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), probes);
  const std::string how(r.ptr, text.data() + text.size());
  const int signal = how == ":int" ? SIGINT : how == ":term" ? SIGTERM : SIGKILL;
  if (r.ec != std::errc() || (signal == SIGKILL && !how.empty()))
    throw InputError("CSFA_TEST_STOP_AFTER_PROBES: expected K, K:int or K:term, got '" + text + "'");
  checkpoint.afterReading = [probes, signal](std::size_t n) {
    if (n == probes) ::raise(signal);
  };
}

// Scans and publishes `folder`; `resumed` (an object) goes into run.json when the run was resumed.
void scanAndPublish(ScanCommand& c, StagedFolder& folder, const TriangleMesh& mesh,
                    ScanCheckpoint* checkpoint, const nlohmann::json& resumed) {
  SimulatedScanOptions& o = c.options;
  o.progress = [](const ScanProgress& p) {
    progress("scan: " + std::to_string(p.probes) + " probes, " + std::to_string(p.points) + " points, " +
             std::to_string(p.open) + " open");
  };
  o.cancel = &interruptRequested();  // Ctrl-C / SIGTERM: the drive loop stops before the next probe
  o.checkpoint = checkpoint;
  streamInto(o, folder, c.files);
  SimulatedScanOptions scanOnly = o;  // evaluated below, while the files are written
  scanOnly.evaluate = false;
  // The accuracy and path.csv are worked out while the scan runs, on the core it leaves idle.
  BesideScan beside({o.evaluate ? &mesh : nullptr, folder.file("path.csv")});
  scanOnly.observe = beside.observer();
  SimulatedScan s = simulateScan(mesh, scanOnly);
  if (s.cancelled) {
    if (checkpoint && !checkpoint->empty())
      throw InterruptedWithCheckpoint(interruptSignal(), checkpoint->checkpointedProbes(), c.out);
    throwIfInterrupted();  // unwinds: nothing is published
  }

  beside.finish(s.scan);
  const nlohmann::json metrics = evaluateWhileWriting(folder, mesh, o, s, c.files.format, &beside);
  nlohmann::json run = runJson(o, s, c.mesh.describe());
  describeFields(c.files, OptionsJson(run["options"]));
  run["mesh_faces"] = mesh.faces.size();
  // --checkpoint-every is not in run.json's options: checkpoints change no output (and a sweep
  // matches its cases by these options).
  if (!resumed.is_null()) {
    run["command_line"] = resumed["original_command_line"];
    run["mesh"] = resumed["original_mesh"];
    run["resumed"] = {{"command_line", commandLine()}, {"replayed_probes", resumed["replayed_probes"]}};
  }
  writeText(folder.file("run.json"), run.dump(2) + "\n");
  folder.commit();  // also removes the checkpoint: the folder it was for is published
  reportScan(s, o.evaluate);
  if (s.robot && !s.robot->startReachable)  // shown even with --quiet: the folder holds no points
    std::cerr
        << "csfa: warning: the start pose is out of the robot's reach (--base, --joint-min/--joint-max): "
           "nothing was scanned\n";
  if (o.evaluate)  // the rim band of the scan's coverage is the beam radius (scan/simulated_scan.h)
    if (const auto w = coverageWarning(s.coverage, o.sensor.beams.beamRadius))
      std::cerr << "csfa: warning: " << *w << "\n";
  std::cout << metrics.dump() << "\n";
}

// A fresh scan, checkpointed when --checkpoint-every was given.
void runFresh(ScanCommand& c, CLI::App& sub) {
  if (c.out.empty()) throw InputError("--out is required (or --resume DIR)");
  if (sub.get_option("--checkpoint-every")->count() > 0 && c.checkpoint.every == 0)
    throw ParameterError("checkpoint_every", "must be a whole number of probes >= 1, got 0");
  validate(c.options);                           // what needs no mesh, before loading it
  StagedFolder folder(c.out, kScanFolderFiles);  // checks --out before the work starts
  const TriangleMesh mesh = c.mesh.load(c.options.step);
  progress("scan: " + c.mesh.describe() + ": " + std::to_string(mesh.faces.size()) + " faces");
  if (c.checkpoint.every == 0) return scanAndPublish(c, folder, mesh, nullptr, {});
  const fs::path where = folder.createCheckpointFolder();
  try {
    ScanCheckpoint checkpoint(where, c.checkpoint.every, describeRun(c, mesh).dump());
    installTestStop(checkpoint);
    scanAndPublish(c, folder, mesh, &checkpoint, {});
  } catch (...) {
    std::error_code ec;
    if (!hasCheckpoint(where)) fs::remove_all(where, ec);  // ours, and empty: stopped before any probe
    throw;
  }
}

// The command stored in a checkpoint, parsed again by the same binding.
ScanCommand storedCommand(const nlohmann::json& run) {
  ScanCommand c;
  CLI::App app;
  const auto binder = addOptions(app, c);
  std::vector<std::string> args = run.at("arguments").get<std::vector<std::string>>();
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    throw InputError(std::string("--resume: the checkpoint's arguments do not parse: ") + e.what());
  }
  binder->apply();
  if (!c.mesh.file.empty() && fs::path(c.mesh.file).is_relative())
    c.mesh.file = (fs::path(run.at("cwd").get<std::string>()) / c.mesh.file).string();
  return c;
}

// An option given beside --resume must say what the checkpoint says.
void checkGivenOptions(CLI::App& sub, ScanCommand& given, ScanCommand& stored) {
  const nlohmann::json g = optionsJson(given), s = optionsJson(stored);
  auto refuse = [](const std::string& flag, const std::string& was, const std::string& now) {
    throw InputError("--resume: the checkpoint's scan ran with " + flag + " " + was + "; " + flag + " " +
                     now + " contradicts it");
  };
  for (const CLI::Option* opt : sub.get_options()) {
    if (opt->count() == 0 || opt->get_lnames().empty()) continue;
    const std::string name = opt->get_lnames().front();
    if (name == "resume" || name == "quiet") continue;
    if (name == "out") {
      if (fs::weakly_canonical(fs::absolute(given.out)) != fs::weakly_canonical(fs::absolute(given.resume)))
        throw InputError("--resume " + given.resume + " and --out " + given.out + " name different folders");
    } else if (name == "mesh") {
      if (fs::weakly_canonical(fs::absolute(given.mesh.file)) != fs::weakly_canonical(stored.mesh.file))
        refuse("--mesh", stored.mesh.describe(), given.mesh.file);
    } else if (name == "piece") {
      if (given.mesh.piece != stored.mesh.piece) refuse("--piece", stored.mesh.piece, given.mesh.piece);
    } else if (name == "scale") {
      if (given.mesh.scale != stored.mesh.scale)
        refuse("--scale", formatNumbers(&stored.mesh.scale, 1), formatNumbers(&given.mesh.scale, 1));
    } else if (name == "record") {
      if (given.options.record != stored.options.record) refuse("--record", "off", "on");
    } else {
      std::string key = name;
      std::replace(key.begin(), key.end(), '-', '_');
      if (g.contains(key) && g[key] != s[key]) refuse(flagFor(key), s[key].dump(), g[key].dump());
    }
  }
}

void runResumed(ScanCommand& given, CLI::App& sub) {
  StagedFolder folder(given.resume,
                      kScanFolderFiles);  // the lock: no other run writes DIR or its checkpoint meanwhile
  const std::optional<fs::path> where = folder.existingCheckpoint();
  if (!where || !hasCheckpoint(*where))
    throw InputError("--resume: " + given.resume +
                     " has no checkpoint to continue (a scan with --checkpoint-every leaves one when it is "
                     "stopped before it finishes)");
  Checkpoint checkpoint = readCheckpoint(*where);
  nlohmann::json run;
  try {
    run = nlohmann::json::parse(checkpoint.run);
    if (!run.is_object() || !run.at("arguments").is_array()) throw std::invalid_argument("no arguments");
  } catch (const std::exception&) {
    throw InputError("checkpoint " + where->string() + ": the run description is corrupt");
  }
  if (run["versions"] != versionsJson())
    throw InputError("--resume: the checkpoint was written by another csfa build (" + run["versions"].dump() +
                     "; this is " + versionsJson().dump() + "): start the scan again");
  ScanCommand c = storedCommand(run);
  c.out = given.resume;
  c.quiet = given.quiet;
  checkGivenOptions(sub, given, c);
  const TriangleMesh mesh = c.mesh.load();
  if (fingerprint(mesh) != run["mesh_fingerprint"])
    throw InputError("--resume: the mesh " + c.mesh.describe() +
                     " is not the one the checkpoint was made with");
  const std::size_t probes = checkpoint.probes();
  progress("scan: " + c.mesh.describe() + ": resuming after " + std::to_string(probes) + " probes");
  std::string description = checkpoint.run;
  ScanCheckpoint resumed(*where, c.checkpoint.every, std::move(description), std::move(checkpoint));
  installTestStop(resumed);
  scanAndPublish(c, folder, mesh, &resumed,
                 {{"original_command_line", run["command_line"]},
                  {"original_mesh", run["mesh"]},
                  {"replayed_probes", probes}});
}

const CommandRegistration kScan{
    "scan", "Simulate a CSFA scan of a mesh with the tri-laser and write points, path and metrics",
    [](CLI::App& sub) {
      auto c = std::make_shared<ScanCommand>();
      auto binder = addOptions(sub, *c);
      return [c, binder, &sub] {
        binder->apply();
        if (c->quiet) setQuiet(true);
        if (c->resume.empty())
          runFresh(*c, sub);
        else
          runResumed(*c, sub);
      };
    }};

}  // namespace
}  // namespace csfa::cli
