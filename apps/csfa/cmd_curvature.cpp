// csfa curvature: per-vertex principal curvatures of a mesh (CGAL jet fitting) and the leaf width they
// imply (Eq. 3), written to an output folder: curvature.ply (MeshLab colours by k1, k2 or quality) and
// curvature.json (summary, the robust maximum `scan --auto-leaf` uses, the Eq. 3 leaf for --step).
#include <cmath>
#include <iostream>
#include <limits>

#include "command.h"
#include "csfa/curvature/principal_curvatures.h"
#include "csfa/error.h"
#include "csfa/io/curvature_files.h"
#include "csfa/io/scan_files.h"
#include "mesh_source.h"

namespace csfa::cli {
namespace {

struct CurvatureArgs {
  MeshSource mesh;
  std::optional<double> step, radius;
  double radiusFactor = 3.0;
  int degree = 2;
  int bins = 40;
  std::string out;
  bool quiet = false;
};

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

void validate(const CurvatureArgs& a) {
  if (a.step && !(*a.step > 0.0 && *a.step <= 1000.0))
    throw ParameterError("--step must be in (0, 1000] mm, got " + std::to_string(*a.step));
  if (a.radius && !(std::isfinite(*a.radius) && *a.radius > 0.0))
    throw ParameterError("--radius must be > 0 mm");
  if (!(std::isfinite(a.radiusFactor) && a.radiusFactor > 0.0))
    throw ParameterError("--radius-edges must be > 0");
  if (a.degree < 2 || a.degree > 4) throw ParameterError("--jet-degree must be in [2, 4]");
  if (a.bins < 1 || a.bins > 10000) throw ParameterError("--bins must be in [1, 10000]");
}

// curvature.json: the method, the extremes, quantiles, histogram and the Eq. (3) leaf for --step.
nlohmann::json curvatureJson(const CurvatureArgs& a, const TriangleMesh& mesh, const PrincipalCurvatures& c,
                             const CurvatureSummary& s) {
  nlohmann::json j;
  j["mesh"] = a.mesh.describe();
  j["vertices"] = s.vertices;
  j["faces"] = mesh.faces.size();
  j["area_mm2"] = s.area;
  j["sign_convention"] =
      "k > 0 where the surface bends away from the sensor-side normal (convex as seen by the sensor)";
  j["method"] = {
      {"jet_degree", a.degree},
      {"radius_mm", c.radius},
      {"mean_edge_mm", c.meanEdge},
      {"radius_source", a.radius ? "--radius" : "--radius-edges x mean edge"},
      {"grown_neighbourhoods", c.grown},
      {"neighbourhood_vertices", {c.minNeighbourhood, c.maxNeighbourhood}},
  };
  j["max_abs_k_per_mm"] = s.maxAbs;
  j["max_k1_per_mm"] = s.maxK1;
  j["min_k2_per_mm"] = s.minK2;
  nlohmann::json q = nlohmann::json::object();
  for (const auto& [p, v] : s.quantiles) {
    char key[32];
    std::snprintf(key, sizeof key, "%g", 100.0 * p);
    q[key] = v;
  }
  j["quantiles_abs_k_per_mm"] = q;
  j["quantile_weighting"] = "vertex area (one third of the incident faces)";
  j["robust_max"] = {
      {"quantile", s.robustQuantile},
      {"k_per_mm", s.robustMax},
      {"definition", "area-weighted quantile of max(|k1|,|k2|); what `csfa scan --auto-leaf` uses"}};
  j["histogram_abs_k"] = {{"edges_per_mm", s.binEdges}, {"vertices", s.binCounts}, {"area_mm2", s.binAreas}};
  j["eq3"] = {
      {"kappa_per_mm", s.robustMax},
      {"max_step_mm", finiteOrNull(s.maxStep)},
      {"step_mm", a.step ? nlohmann::json(*a.step) : nlohmann::json()},
      {"leaf_width_mm", s.leafWidth ? nlohmann::json(*s.leafWidth) : nlohmann::json()},
      {"leaf_over_step", s.leafWidth ? nlohmann::json(*s.leafWidth / *a.step) : nlohmann::json()},
  };
  j["command_line"] = commandLine();
  j["versions"] = versionsJson();
  return j;
}

void run(const CurvatureArgs& a) {
  if (a.quiet) setQuiet(true);
  validate(a);
  PrincipalCurvatureOptions o;
  o.radius = a.radius;
  o.radiusFactor = a.radiusFactor;
  o.jetDegree = a.degree;
  CurvatureSummaryOptions so;
  so.step = a.step;
  so.bins = a.bins;

  StagedFolder folder(a.out, {"curvature.json", "curvature.ply"});
  const TriangleMesh mesh = a.mesh.load();
  progress("curvature: " + a.mesh.describe() + ": " + std::to_string(mesh.vertices.size()) + " vertices");
  const PrincipalCurvatures c = principalCurvatures(mesh, o);
  const CurvatureSummary s = summarizeCurvature(c, so);
  writeCurvaturePly(folder.file("curvature.ply"), mesh, c);

  // A step Eq. (3) has no leaf for is refused, as `csfa scan --kappa` refuses it.
  if (a.step && !s.leafWidth) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "--step %g mm is too large for this mesh: Eq. (3) has a positive leaf width only "
                  "for steps below 2 / kappa = %g mm (kappa %g 1/mm)",
                  *a.step, s.maxStep, s.robustMax);
    throw ParameterError(text);
  }
  writeText(folder.file("curvature.json"), curvatureJson(a, mesh, c, s).dump(2) + "\n");
  folder.commit();

  char line[200];
  std::snprintf(line, sizeof line, "max |k| %.6g 1/mm, 99.5%% %.6g 1/mm (R %.1f mm), radius %.2f mm",
                s.maxAbs, s.robustMax,
                s.robustMax > 0 ? 1.0 / s.robustMax : std::numeric_limits<double>::infinity(), c.radius);
  progress(std::string("curvature: ") + line);
  nlohmann::json brief = {{"max_abs_k_per_mm", s.maxAbs},
                          {"robust_max_k_per_mm", s.robustMax},
                          {"max_step_mm", finiteOrNull(s.maxStep)},
                          {"leaf_width_mm", s.leafWidth ? nlohmann::json(*s.leafWidth) : nlohmann::json()}};
  std::cout << brief.dump() << "\n";
}

const CommandRegistration kCurvature{
    "curvature", "Principal curvatures of a mesh (CGAL jet fitting) and the leaf width of Eq. 3",
    [](CLI::App& sub) {
      auto a = std::make_shared<CurvatureArgs>();
      a->mesh.addOptions(sub);
      sub.add_option(
          "--step", a->step,
          "Step d, mm, in (0, 1000]: report the Eq. 3 leaf width for it (an error when d >= 2 / kappa)");
      sub.add_option("--radius", a->radius,
                     "Geodesic neighbourhood radius of the fit, mm (default: --radius-edges)");
      sub.add_option("--radius-edges", a->radiusFactor, "Default radius in mean edge lengths")
          ->default_val(3.0);
      sub.add_option("--jet-degree", a->degree, "Degree of the fitted jet, 2..4")->default_val(2);
      sub.add_option("--bins", a->bins, "Histogram bins over [0, max |k|]")->default_val(40);
      sub.add_option("--out", a->out, "Output folder")->required();
      sub.add_flag("--quiet", a->quiet, "No progress on stderr");
      return [a] { run(*a); };
    }};

}  // namespace
}  // namespace csfa::cli
