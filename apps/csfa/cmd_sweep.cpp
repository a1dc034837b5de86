// csfa sweep: the scans of a SPEC's Cartesian product (README, Sweeps), run here on all cores through
// the library's TBB sweep (scan/sweep.h), or emitted as `csfa scan` command lines for GNU parallel or
// as a Slurm job array; `csfa sweep collect DIR` merges the cases' metrics into one table.
#include <tbb/info.h>

#include <algorithm>
#include <iostream>
#include <map>
#include <optional>

#include "command.h"
#include "csfa/io/scan_files.h"
#include "csfa/scan/sweep.h"
#include "option_binding.h"
#include "scan_output.h"
#include "sweep_collect.h"
#include "sweep_spec.h"

namespace csfa::cli {
namespace {

namespace fs = std::filesystem;

struct SweepCommand {
  std::string spec, out, jobs, slurm, collectDir;
  std::size_t slurmTasks = 0;
  bool quiet = false;
  CLI::App* collect = nullptr;
};

fs::path executable() { return fs::read_symlink("/proc/self/exe"); }

std::string commandText(const SpecCase& c, const fs::path& out) {
  std::string line = shellQuote(executable().string());
  for (const std::string& a : scanArguments(c, out / c.folder)) line += " " + shellQuote(a);
  return line;
}

void writeCase(const SpecCase& c, const SimulatedScan& s, const TriangleMesh& mesh, const fs::path& out) {
  StagedFolder folder(out / c.folder, kScanFolderFiles);
  writeScanFiles(folder, s, c.options.step, c.options.evaluate, false, c.files.format);
  nlohmann::json run = runJson(c.options, s, c.mesh.describe());
  run["options"] = optionsJson(c);
  std::vector<std::string> argv{executable().string()};
  for (const std::string& a : scanArguments(c, out / c.folder)) argv.push_back(a);
  run["command_line"] = argv;  // the equivalent `csfa scan`
  run["mesh_faces"] = mesh.faces.size();
  writeText(folder.file("run.json"), run.dump(2) + "\n");
  folder.commit();
}

// The cases of a local run not yet finished under `out`, and their meshes (loaded once each).
struct LocalRun {
  std::vector<const SpecCase*> todo;
  std::map<std::string, TriangleMesh> meshes;  // by MeshSource::describe()
};

// Loads the meshes and checks each case's part against its step, before anything is written: a mesh
// that cannot be read, or a part in another unit, ends the sweep with nothing written.
LocalRun prepareLocal(const SweepPlan& plan, const fs::path& out) {
  LocalRun run;
  for (const SpecCase& c : plan.cases)
    if (!holdsCase(out / c.folder, c)) run.todo.push_back(&c);
  for (const SpecCase* c : run.todo)
    if (!run.meshes.count(c->mesh.describe())) run.meshes.emplace(c->mesh.describe(), c->mesh.load());
  for (const SpecCase* c : run.todo)
    c->mesh.checkPartSize(run.meshes.at(c->mesh.describe()), c->options.step);
  return run;
}

// Runs the cases not yet finished in batches of a few per core, writing each batch's folders before
// the next starts, so an interrupted sweep keeps what it finished.
void runLocal(const SweepPlan& plan, const LocalRun& run, const fs::path& out) {
  const std::vector<const SpecCase*>& todo = run.todo;
  const std::map<std::string, TriangleMesh>& meshes = run.meshes;
  progress("sweep: " + std::to_string(plan.cases.size()) + " cases, " +
           std::to_string(plan.cases.size() - todo.size()) + " finished, " + std::to_string(todo.size()) +
           " to run");
  const std::size_t batch = 2 * static_cast<std::size_t>(std::max(1, tbb::info::default_concurrency()));
  for (std::size_t first = 0; first < todo.size(); first += batch) {
    const std::size_t last = std::min(todo.size(), first + batch);
    std::vector<csfa::SweepCase> cases;
    for (std::size_t i = first; i < last; ++i)
      cases.push_back({&meshes.at(todo[i]->mesh.describe()), todo[i]->options});
    const std::vector<SimulatedScan> results = sweep(cases);
    for (std::size_t i = first; i < last; ++i)
      writeCase(*todo[i], results[i - first], meshes.at(todo[i]->mesh.describe()), out);
    progress("sweep: " + std::to_string(last) + " of " + std::to_string(todo.size()) + " run");
  }
}

std::string slurmScript(const SweepPlan& plan, const fs::path& out, std::size_t tasks) {
  const std::size_t n = plan.cases.size();
  tasks = std::clamp<std::size_t>(tasks == 0 ? n : tasks, 1, std::min<std::size_t>(n, 1000));
  const std::size_t per = (n + tasks - 1) / tasks;
  tasks = (n + per - 1) / per;
  std::string s = "#!/bin/bash\n# csfa sweep: " + std::to_string(n) + " cases in " + std::to_string(tasks) +
                  " array tasks of up to " + std::to_string(per) + "; then: csfa sweep collect " +
                  shellQuote(out.string()) + "\n#SBATCH --job-name=csfa-sweep\n#SBATCH --array=0-" +
                  std::to_string(tasks - 1) + "\n#SBATCH --output=" + out.string() +
                  "/slurm-%A_%a.out\nset -euo pipefail\nrun_case() {\n  case \"$1\" in\n";
  for (const SpecCase& c : plan.cases)
    s += "    " + std::to_string(c.index) + ") " + commandText(c, out) + " ;;\n";
  s += "  esac\n}\ntask=${SLURM_ARRAY_TASK_ID:?run it with sbatch, or set SLURM_ARRAY_TASK_ID}\n";
  s += "for ((i = task * " + std::to_string(per) + "; i < (task + 1) * " + std::to_string(per) + " && i < " +
       std::to_string(n) + "; ++i)); do run_case \"$i\"; done\n";
  return s;
}

void collect(const fs::path& dir) {
  const CollectReport r = collectSweep(dir);
  progress("sweep collect: " + std::to_string(r.found) + " of " + std::to_string(r.cases) + " cases -> " +
           (dir / "sweep.csv").string());
  for (const std::string& f : r.missing) std::cerr << "sweep collect: missing " << f << "\n";
  for (const std::string& f : r.duplicated) std::cerr << "sweep collect: duplicated " << f << "\n";
  for (const std::string& f : r.stray) std::cerr << "sweep collect: not a case of the spec: " << f << "\n";
  if (!r.missing.empty() || !r.duplicated.empty())
    throw InputError("sweep collect: " + std::to_string(r.missing.size()) + " missing and " +
                     std::to_string(r.duplicated.size()) + " duplicated cases (see sweep.json)");
}

void run(const SweepCommand& c) {
  if (c.quiet) setQuiet(true);
  if (c.collect->parsed()) return collect(c.collectDir);
  if (c.spec.empty()) throw InputError("sweep: give a SPEC file (or: csfa sweep collect DIR)");
  if (c.out.empty()) throw InputError("sweep: --out DIR is required");
  const SweepPlan plan = readSweepSpec(c.spec);
  const fs::path out = fs::absolute(c.out).lexically_normal();
  std::string jobs, slurm;
  for (const SpecCase& sc : plan.cases) jobs += commandText(sc, out) + "\n";
  if (!c.slurm.empty()) slurm = slurmScript(plan, out, c.slurmTasks);
  const bool local = c.jobs.empty() && c.slurm.empty();
  const std::optional<LocalRun> prepared = local ? std::optional(prepareLocal(plan, out)) : std::nullopt;
  fs::create_directories(out);
  writeText(out / "sweep_spec.json", plan.spec.dump(2) + "\n");
  if (!c.jobs.empty()) writeText(c.jobs, jobs);
  if (!c.slurm.empty()) {
    writeText(c.slurm, slurm);
    fs::permissions(c.slurm, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  }
  if (!c.jobs.empty() || !c.slurm.empty()) {
    progress("sweep: " + std::to_string(plan.cases.size()) + " cases emitted");
    return;
  }
  runLocal(plan, *prepared, out);
  collect(out);
}

const CommandRegistration kSweep{
    "sweep", "Run a grid of scans from a JSON SPEC here on all cores, or emit it for GNU parallel or Slurm",
    [](CLI::App& sub) {
      auto c = std::make_shared<SweepCommand>();
      sub.add_option("spec", c->spec,
                     "SPEC file: {\"pieces\": [...], \"meshes\": [...], \"<scan option>\": [values]}");
      sub.add_option("--out", c->out, "Output folder: one scan folder per case, sweep.csv, sweep.json");
      sub.add_option("--emit-jobs", c->jobs,
                     "Write one `csfa scan` command line per case to this file instead of running");
      sub.add_option("--emit-slurm", c->slurm,
                     "Write an sbatch job-array script to this file instead of running");
      sub.add_option("--slurm-tasks", c->slurmTasks,
                     "Array tasks of --emit-slurm (default: one per case, at most 1000)");
      sub.add_flag("--quiet", c->quiet, "No progress on stderr");
      c->collect = sub.add_subcommand(
          "collect", "Merge the metrics of every case under DIR into DIR/sweep.csv and sweep.json");
      c->collect->add_option("dir", c->collectDir, "A sweep's output folder")->required();
      return [c] { run(*c); };
    }};

}  // namespace
}  // namespace csfa::cli
