// csfa raster: the post-processing step of the paper. From a finished scan folder's points.ply (ASCII
// or binary; positions and normals) an ordered boustrophedon raster path for the NDT pass, rows along
// --prefer (default: the cloud's principal axis), split at holes and cut-outs (planner/raster_path.h).
// Writes raster.csv, raster.ply and raster.json into --out, all or nothing. --spacing defaults to the
// step in the scan's run.json; --mesh / --piece adds the raster's coverage of the part.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "command.h"
#include "csfa/error.h"
#include "csfa/io/raster_files.h"
#include "csfa/io/scan_files.h"
#include "csfa/metrics/coverage.h"
#include "csfa/planner/raster_path.h"
#include "mesh_source.h"
#include "option_binding.h"
#include "raster_metrics.h"
#include "scan_metrics.h"

namespace csfa::cli {
namespace {

struct RasterCommand {
  RasterOptions options;
  MeshSource mesh;
  std::string scan, out;
  bool quiet = false;
  CLI::App* sub = nullptr;
};

// The step the scan was made with (run.json's options.step), when the folder has a readable one.
std::optional<double> scanStep(const std::filesystem::path& dir) {
  std::ifstream in(dir / "run.json");
  if (!in) return std::nullopt;
  const nlohmann::json run = nlohmann::json::parse(in, nullptr, false);
  if (run.is_discarded()) throw InputError((dir / "run.json").string() + ": not valid JSON");
  const auto options = run.find("options");
  if (options == run.end() || !options->is_object()) return std::nullopt;
  const auto step = options->find("step");
  if (step == options->end() || !step->is_number()) return std::nullopt;
  return step->get<double>();
}

nlohmann::json rasterJson(const RasterCommand& c, const RasterPath& r, std::size_t points,
                          const std::optional<CoverageReport>& coverage) {
  nlohmann::json j = rasterMetricsJson(r, points, c.options.spacing, coverage);
  j["scan"] = c.scan;
  j["mesh"] = coverage ? nlohmann::json(c.mesh.describe()) : nlohmann::json();
  nlohmann::json options;
  RasterOptions written = c.options;
  describeFields(written, OptionsJson(options));
  j["options"] = options;
  j["command_line"] = commandLine();
  j["versions"] = versionsJson();
  return j;
}

// Below this share of the scan's points reached (RasterPath::pointsReached) the raster is warned about.
constexpr double kFewPointsReached = 0.95;

// "(0, 0, 1) (--prefer)", "(0.035, 0.999, 0) (the points' principal axis)".
std::string describe(const RasterPath& r) {
  char v[96];
  std::snprintf(v, sizeof v, "(%.3g, %.3g, %.3g)", r.direction.x(), r.direction.y(), r.direction.z());
  const std::string source = r.directionSource == "prefer" ? "--prefer" : "the points' " + r.directionSource;
  return std::string(v) + " (" + source + ")";
}

void run(RasterCommand& c) {
  if (c.quiet) setQuiet(true);
  const std::filesystem::path dir(c.scan);
  if (!std::filesystem::is_directory(dir)) throw InputError("--scan: " + c.scan + " is not a folder");
  const std::filesystem::path ply = dir / "points.ply";
  if (!std::filesystem::is_regular_file(ply))
    throw InputError("--scan: " + c.scan + " holds no points.ply (not a finished scan folder)");
  if (c.sub->count("--spacing") == 0) {
    const std::optional<double> step = scanStep(dir);
    if (!step) throw ParameterError("spacing", "not given and the scan folder's run.json names no step");
    c.options.spacing = *step;
  }
  validate(c.options);
  const OrientedPointCloud cloud = readOrientedPointCloud(ply);
  if (cloud.points.empty()) throw InputError(ply.string() + ": no points");
  const bool withMesh = !c.mesh.file.empty() || !c.mesh.piece.empty();
  std::optional<TriangleMesh> mesh;
  if (withMesh) mesh = c.mesh.load(c.options.spacing);

  StagedFolder folder(c.out, {"raster.csv", "raster.ply", "raster.json"});
  const RasterPath r = rasterPath(cloud.points, cloud.normals, c.options);
  std::optional<CoverageReport> coverage;
  if (mesh) {
    CoverageOptions co;
    co.step = c.options.spacing;
    coverage = evaluateCoverage(*mesh, r.points, co);
  }
  writeRasterCsv(folder.file("raster.csv"), r);
  writeRasterPly(folder.file("raster.ply"), r, c.options.spacing);
  const nlohmann::json j = rasterJson(c, r, cloud.points.size(), coverage);
  writeText(folder.file("raster.json"), j.dump(2) + "\n");
  folder.commit();
  progress("raster: " + std::to_string(r.points.size()) + " waypoints in " + std::to_string(r.rows) +
           " rows, " + std::to_string(r.segments.size()) + " segments, " + std::to_string(r.jumps) +
           " jumps");
  if (r.pointsReached < kFewPointsReached)
    progress("raster: warning: the rows reach only " + formatNumber(100.0 * r.pointsReached) +
             " % of the scan's points (within d of a waypoint): the row direction " + describe(r) +
             " cannot be kept across this surface; try another --prefer");
  if (coverage)
    if (const auto w = coverageWarning(*coverage, CoverageOptions().rimBand))
      std::cerr << "csfa: warning: " << *w << "\n";
  nlohmann::json brief;
  for (const char* key : {"waypoints", "length_mm", "rows", "segments", "jumps", "jumps_length_mm",
                          "max_spacing_mm", "length_over_points_spacing", "points_reached", "coverage"})
    brief[key] = j[key];
  std::cout << brief.dump() << "\n";
}

const CommandRegistration kRaster{
    "raster", "Raster path for the NDT pass from a finished scan's points and normals (post-processing)",
    [](CLI::App& sub) {
      auto c = std::make_shared<RasterCommand>();
      auto binder = std::make_shared<OptionBinder>(sub);
      c->sub = &sub;
      sub.add_option("--scan", c->scan, "A finished scan folder (its points.ply, ASCII or binary)")
          ->required();
      describeFields(c->options, *binder);
      c->mesh.addOptions(sub);
      sub.add_option("--out", c->out, "Output folder")->required();
      sub.add_flag("--quiet", c->quiet, "No progress on stderr");
      return [c, binder] {
        binder->apply();
        run(*c);
      };
    }};

}  // namespace
}  // namespace csfa::cli
