#include "csfa/scan/planner_setup.h"

#include <cmath>
#include <cstdio>

#include "csfa/curvature/principal_curvatures.h"
#include "csfa/error.h"
#include "csfa/mesh/triangle_mesh.h"
#include "csfa/planner/leaf_width.h"

namespace csfa {

namespace {

// Eq. (3) at the setup's step for curvature `kappa`, blaming `key` (the option the curvature came from)
// for a step too large for it or a leaf out of range.
double leafFromCurvature(const PlannerSetup& o, double kappa, const std::string& key) {
  double w = 0.0;
  try {
    w = leafWidthForCurvature(o.step, kappa);
  } catch (const ParameterError& e) {
    throw ParameterError(key, e.detail());
  }
  if (w < 0.01 * o.step)
    throw ParameterError(
        key, "Eq. (3) gives a leaf width of " + formatNumber(w) + " mm for step " + formatNumber(o.step) +
                 " mm and curvature " + formatNumber(kappa) +
                 " 1/mm, less than a hundredth of the step: the step is too large for the part");
  return w;
}

void resolveCell(const PlannerSetup& o, const TriangleMesh* mesh, ResolvedPlanner& r) {
  if (o.online) {
    r.cell = kOnlineRadiusPerStep * o.step;
    r.cellSource = "online: proximity memory, exclusion radius d/sqrt(2)";
  } else if (o.leafWidth) {
    r.cell = *o.leafWidth;
    r.cellSource = "--leaf";
  } else if (o.kappa) {
    r.cell = leafFromCurvature(o, *o.kappa, "kappa");
    r.cellSource = "Eq. (3) with --kappa";
    r.kappa = o.kappa;
  } else if (o.autoLeaf) {
    if (!mesh)
      throw ParameterError("auto_leaf", "needs the mesh's curvature: give a mesh, or kappa or leaf instead");
    const CurvatureSummary c = summarizeCurvature(principalCurvatures(*mesh));
    r.kappa = c.robustMax;
    r.cell = leafFromCurvature(o, c.robustMax, "auto_leaf");
    char text[160];
    std::snprintf(text, sizeof text,
                  "auto: Eq. (3) with the %.1f%% area quantile of max(|k1|,|k2|) = %.6g 1/mm",
                  100.0 * c.robustQuantile, c.robustMax);
    r.cellSource = text;
  }
  if (!o.online && o.memory == MemoryBackend::Proximity)
    r.cellSource += ", used as the proximity memory's exclusion radius";
}

}  // namespace

PlannerKind parsePlannerKind(const std::string& name) {
  if (name == "csfa") return PlannerKind::Csfa;
  if (name == "spline") return PlannerKind::Spline;
  throw ParameterError("planner", "must be csfa or spline, got '" + name + "'");
}

std::string toString(PlannerKind kind) { return kind == PlannerKind::Csfa ? "csfa" : "spline"; }

namespace {

void validateSpline(const PlannerSetup& o) {
  if (o.online || o.leafWidth || o.kappa || o.autoLeaf || o.memory)
    throw ParameterError("planner",
                         "spline keeps no leaf memory: give none of kappa, leaf, auto_leaf, online, memory");
  SplineOptions s;
  s.step = o.step;
  s.workspace = Aabb{Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()};  // checked in resolvePlanner
  s.domain = o.domain;
  s.knotSpan = o.splineKnotSpan;
  s.smoothing = o.splineSmoothing;
  s.refitEvery = o.splineRefitEvery;
  validate(s);
}

// Whether the crease retries are on (CreaseRetryOptions::enabled): on, or auto with online.
bool retriesOn(const PlannerSetup& o) {
  return o.creaseRetry == "on" || (o.creaseRetry == "auto" && o.online);
}

}  // namespace

void validate(const PlannerSetup& o) {
  if (!(o.step > 0.0 && o.step <= 1000.0))
    throw ParameterError("step", "must be in (0, 1000] mm, got " + formatNumber(o.step));
  if (!(o.reachMargin >= 0.0 && o.reachMargin <= 1e5))
    throw ParameterError("reach_margin", "must be in [0, 1e5] mm, got " + formatNumber(o.reachMargin));
  if (o.reach && (o.reach->empty() || !o.reach->min.allFinite() || !o.reach->max.allFinite()))
    throw ParameterError("reach", "the workspace box is empty or not finite");
  if (o.planner == PlannerKind::Spline) return validateSpline(o);
  if (o.domain) throw ParameterError("domain", "applies to planner spline only");
  if (o.autoLeaf && o.kappa) throw ParameterError("auto_leaf", "excludes kappa: give one of them");
  if (o.online && (o.leafWidth || o.kappa || o.autoLeaf))
    throw ParameterError("online", "needs neither kappa, auto_leaf nor leaf: give none of them");
  if (o.online && o.memory)
    throw ParameterError("memory", "does not apply to online, which always uses the proximity memory");
  if (o.creaseRetry != "auto" && o.creaseRetry != "on" && o.creaseRetry != "off")
    throw ParameterError("crease_retry", "must be auto, on or off, got '" + o.creaseRetry + "'");
  if (!o.online && !o.leafWidth && !o.kappa && !o.autoLeaf)
    throw ParameterError(
        "kappa", "give kappa (max principal curvature, 1/mm), auto_leaf, leaf (leaf width, mm) or online");
  if (o.kappa && !o.leafWidth) leafFromCurvature(o, *o.kappa, "kappa");  // a step too large for it
  validate(RowRules{o.order, o.prefer.has_value(), o.armRows, o.parallelRows, o.staggerRows, retriesOn(o)});
}

ResolvedPlanner resolvePlanner(const PlannerSetup& o, const TriangleMesh* mesh) {
  validate(o);
  ResolvedPlanner r;
  r.kind = o.planner;
  if (o.planner == PlannerKind::Spline) {
    if (!o.reach && !mesh)
      throw ParameterError("reach", "is required without a mesh (the workspace box, mm)");
    SplineOptions& s = r.spline;
    s.step = o.step;
    s.workspace = o.reach ? *o.reach : boundingBox(*mesh).grown(o.reachMargin);
    s.domain = o.domain;
    s.form = o.splineForm;
    s.knotSpan = o.splineKnotSpan;
    s.smoothing = o.splineSmoothing;
    s.refitEvery = o.splineRefitEvery;
    s.probeBudget = o.probeBudget;
    validate(s);
    r.options.step = o.step;
    r.options.workspace = s.workspace;
    r.options.probeBudget = o.probeBudget;
    r.cell = o.step;
    r.cellSource = "spline: " + toString(s.form) + " B-spline raster at pitch d (no leaf memory)";
    return r;
  }
  resolveCell(o, mesh, r);
  if (!o.reach && !mesh) throw ParameterError("reach", "is required without a mesh (the workspace box, mm)");
  CsfaOptions& c = r.options;
  c.step = o.step;
  c.memory = o.online ? MemoryBackend::Proximity : o.memory.value_or(MemoryBackend::Hash);
  (c.memory == MemoryBackend::Proximity ? c.exclusionRadius : c.leafWidth) = r.cell;
  c.workspace = o.reach ? *o.reach : boundingBox(*mesh).grown(o.reachMargin);
  c.rule = o.rule;
  c.probeBudget = o.probeBudget;
  c.recordDropped = o.recordDropped;
  c.order = o.order;
  c.prefer = o.prefer;
  c.saddleRows = o.saddleRows;
  c.flatterRows = o.flatterRows;
  c.parallelRows = o.parallelRows;
  c.staggerRows = o.staggerRows;
  c.armRows = o.armRows;
  c.retry.enabled = retriesOn(o);
  c.retry.halvings = o.creaseHalvings;
  c.retry.tiltDeg = o.creaseTilt;
  c.retry.aperture = o.creaseAperture;
  c.retry.refine = o.creaseRefine;
  try {
    validate(c);
  } catch (const ParameterError& e) {
    // The cell is the user's only when it came from --leaf; name the option it came from.
    const bool cellError = e.option() == "leaf" || e.option() == "exclusion_radius";
    const std::string from = o.online ? "online" : o.leafWidth ? "leaf" : o.kappa ? "kappa" : "auto_leaf";
    if (cellError)
      throw ParameterError(from, o.leafWidth ? e.detail() : e.detail() + " (" + r.cellSource + ")");
    throw;
  }
  return r;
}

std::unique_ptr<Planner> makePlanner(const ResolvedPlanner& r) {
  if (r.kind == PlannerKind::Spline) return std::make_unique<SplinePlanner>(r.spline);
  return std::make_unique<CsfaPlanner>(r.options);
}

}  // namespace csfa
