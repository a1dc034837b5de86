// csfa view: one self-contained HTML page of a scan folder (`csfa view DIR --out scan.html`): the part,
// the discovered points coloured by a metric, the probe path, the boundary probes and a slider that
// replays the probes in order. three.js is compiled into the binary, so the page needs no network.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.h"
#include "csfa/error.h"
#include "csfa/io/parse.h"
#include "csfa/io/scan_files.h"
#include "csfa/mesh/load.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/metrics/coverage.h"
#include "mesh_source.h"
#include "view_metrics.h"
#include "view_page.h"

namespace csfa::cli {
namespace {

namespace fs = std::filesystem;

struct ViewArgs {
  std::string dir;
  std::string out;
  MeshSource mesh;
  std::string colour = "nn";
  std::size_t maxPoints = ViewPageOptions{}.maxPoints;
};

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open for reading");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// One probe row of path.csv: index,target_x,target_y,target_z,result,measured_x,measured_y,measured_z.
ViewProbe parseProbeRow(const std::string& line, const std::string& where) {
  std::vector<std::string> cells;
  std::stringstream row(line);
  for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
  if (cells.size() < 5) throw InputError(where + ": expected at least 5 comma-separated fields");
  ViewProbe probe;
  try {
    for (int k = 0; k < 3; ++k) {
      std::size_t used = 0;
      const std::string& cell = cells[static_cast<std::size_t>(k + 1)];
      probe.target[k] = std::stod(cell, &used);
      if (used != cell.size() || !std::isfinite(probe.target[k])) throw std::invalid_argument(cell);
    }
  } catch (const std::exception&) {
    throw InputError(where + ": target is not three finite numbers");
  }
  if (cells[4] != "surface" && cells[4] != "boundary")
    throw InputError(where + ": result '" + cells[4] + "' is neither surface nor boundary");
  probe.boundary = cells[4] == "boundary";
  return probe;
}

std::vector<ViewProbe> readPath(const fs::path& file) {
  std::stringstream text(slurp(file));
  std::string line;
  if (!std::getline(text, line) || line.rfind("index,target_x,target_y,target_z,result", 0) != 0)
    throw InputError(file.string() +
                     ": not a csfa path.csv (header index,target_x,target_y,target_z,result,...)");
  std::vector<ViewProbe> probes;
  for (std::size_t n = 2; std::getline(text, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    probes.push_back(parseProbeRow(line, file.string() + ":" + std::to_string(n)));
  }
  return probes;
}

// The i-th surface probe found the i-th point. When the counts disagree (a folder from another tool),
// points are spread over the surface probes in proportion, which keeps the replay monotone.
std::vector<std::size_t> probesOfPoints(const std::vector<ViewProbe>& probes, std::size_t points) {
  std::vector<std::size_t> surface;
  for (std::size_t i = 0; i < probes.size(); ++i)
    if (!probes[i].boundary) surface.push_back(i);
  std::vector<std::size_t> out(points, probes.empty() ? 0 : probes.size() - 1);
  if (surface.empty()) return out;
  for (std::size_t i = 0; i < points; ++i)
    out[i] = surface.size() == points ? surface[i] : surface[i * surface.size() / points];
  return out;
}

nlohmann::json readRunJson(const fs::path& file) {
  if (!fs::exists(file)) return nlohmann::json::object();
  try {
    nlohmann::json run = nlohmann::json::parse(slurp(file));
    if (!run.is_object()) throw InputError(file.string() + ": not a JSON object");
    return run;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string() + ": malformed JSON (" + std::string(e.what()) + ")");
  }
}

// "--scale F" as typed on the scan's command line (run.json keeps the command line, not the factor).
double scaleFromRun(const nlohmann::json& run) {
  const auto line = run.value("command_line", nlohmann::json::array());
  for (std::size_t i = 0; line.is_array() && i + 1 < line.size(); ++i)
    if (line[i] == "--scale" && line[i + 1].is_string())
      return parseNumbers(line[i + 1].get<std::string>(), "run.json command line --scale", {1},
                          "a number")[0];
  return 1.0;
}

// The part: --mesh / --piece if given, else what run.json names ("piece:NAME" or a file path, tried as
// typed and relative to the scan folder). A named file that is gone is a warning, not an error.
std::optional<MeshSource> meshFromRun(const nlohmann::json& run, const fs::path& dir) {
  const auto it = run.find("mesh");
  if (it == run.end() || !it->is_string()) return std::nullopt;
  const std::string name = it->get<std::string>();
  if (name.empty()) return std::nullopt;  // a replay or serve session without a mesh
  MeshSource source;
  if (name.rfind("piece:", 0) == 0) {
    source.piece = name.substr(6);
    return source;
  }
  for (const fs::path& candidate : {fs::path(name), dir / name})
    if (fs::exists(candidate)) {
      source.file = candidate.string();
      source.scale = scaleFromRun(run);
      return source;
    }
  progress("warning: csfa view: the scan's mesh " + name + " is not found; showing no part (give --mesh)");
  return std::nullopt;
}

std::optional<TriangleMesh> loadPart(const ViewArgs& a, const nlohmann::json& run, std::string& name) {
  std::optional<MeshSource> source;
  if (a.mesh.scale != 1.0 && a.mesh.file.empty()) throw ParameterError("--scale applies to --mesh files");
  if (!a.mesh.file.empty() || !a.mesh.piece.empty())
    source = a.mesh;
  else
    source = meshFromRun(run, a.dir);
  if (!source) return std::nullopt;
  name = source->describe();
  return source->load();
}

// Every metric the page can switch between, `colour` first: nearest-neighbour distance and discovery
// order always, the point error when the part is known (its nearest faces also give the normals that
// let the page hide points and path on the far side of the part).
std::vector<ViewMetric> metricsFor(const std::string& colour, ViewScene& scene) {
  if (colour == "error" && !scene.mesh)
    throw ParameterError("--color error needs the part: give --mesh FILE or --piece NAME");
  std::vector<ViewMetric> metrics;
  metrics.push_back(
      {"nn", "distance to the nearest other point (mm)", nearestNeighbourDistances(scene.points)});
  ViewMetric order{"order", "discovery order (point index)", {}};
  for (std::size_t i = 0; i < scene.points.size(); ++i) order.values.push_back(static_cast<double>(i));
  metrics.push_back(std::move(order));
  if (scene.mesh) {
    MeshProximity near = proximityToMesh(*scene.mesh, scene.points);
    metrics.push_back({"error", "point error: distance to the part surface (mm)", std::move(near.distance)});
    scene.pointNormals = std::move(near.normal);
    std::vector<Eigen::Vector3d> targets;
    for (const auto& probe : scene.probes) targets.push_back(probe.target);
    scene.probeNormals = proximityToMesh(*scene.mesh, targets).normal;
  }
  std::stable_partition(metrics.begin(), metrics.end(), [&](const ViewMetric& m) { return m.key == colour; });
  return metrics;
}

// Written beside the target and renamed into place, so a failed run leaves no partial page.
void writePage(const std::string& page, const fs::path& out) {
  const fs::path partial = out.string() + ".partial";
  try {
    writeText(partial, page);
  } catch (const InputError&) {
    std::error_code ignored;
    fs::remove(partial, ignored);
    throw InputError("--out " + out.string() + ": cannot write there");
  }
  std::error_code ec;
  fs::rename(partial, out, ec);
  if (ec) {
    fs::remove(partial, ec);
    throw InputError("--out " + out.string() + ": cannot write there");
  }
}

void runView(const ViewArgs& a) {
  const fs::path dir(a.dir);
  if (!fs::is_directory(dir)) throw InputError(a.dir + ": not a folder");
  if (!fs::exists(dir / "points.ply")) throw InputError(a.dir + ": no points.ply (not a csfa scan folder)");
  if (a.out.empty()) throw ParameterError("view: --out FILE.html is required");
  ViewScene scene;
  scene.points = readPointCloud(dir / "points.ply");
  if (fs::exists(dir / "path.csv")) scene.probes = readPath(dir / "path.csv");
  scene.pointProbe = probesOfPoints(scene.probes, scene.points.size());
  const nlohmann::json run = readRunJson(dir / "run.json");
  const auto config = run.value("configuration", nlohmann::json::object());
  if (config.is_object() && config.contains("step_mm") && config["step_mm"].is_number())
    scene.step = config["step_mm"].get<double>();
  const std::optional<TriangleMesh> part = loadPart(a, run, scene.meshName);
  scene.mesh = part ? &*part : nullptr;
  scene.metrics = metricsFor(a.colour, scene);
  fs::path name = fs::absolute(dir).lexically_normal();
  if (name.filename().empty()) name = name.parent_path();  // "scans/part/"
  scene.title = "csfa scan " + name.filename().string();
  writePage(viewPage(scene, {a.maxPoints}), a.out);
  progress("csfa view: wrote " + a.out + " (" + std::to_string(scene.points.size()) + " points, " +
           std::to_string(scene.probes.size()) + " probes)");
}

const CommandRegistration kView{
    "view", "Write a scan folder as one self-contained HTML page (three.js, opens from disk)",
    [](CLI::App& sub) {
      auto a = std::make_shared<ViewArgs>();
      sub.add_option("dir", a->dir, "Scan folder written by csfa scan (points.ply, path.csv, run.json)")
          ->required();
      sub.add_option("--out,-o", a->out, "Output HTML file")->required();
      a->mesh.addOptions(sub);
      sub.add_option("--color", a->colour,
                     "Initial point colour (the page switches between them): nn (distance to the nearest "
                     "neighbour), order (discovery), error (distance to the part)")
          ->check(CLI::IsMember({"nn", "order", "error"}))
          ->default_val("nn");
      sub.add_option("--max-points", a->maxPoints,
                     "Draw at most this many points and probes (uniform decimation)")
          ->default_val(a->maxPoints)
          ->check(CLI::Range(std::size_t{1}, std::size_t{100000000}));
      sub.add_flag_callback(
          "--quiet", [] { setQuiet(true); }, "No progress on stderr");
      return [a] { runView(*a); };
    }};

}  // namespace
}  // namespace csfa::cli
