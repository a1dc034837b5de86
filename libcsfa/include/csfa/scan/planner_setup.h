#pragma once
// The planner options a user gives, the same for a simulated scan, a replay and `csfa serve`, and
// how they resolve into CsfaOptions: the memory cell from --kappa (Eq. 3), --leaf, --auto-leaf (the
// mesh's curvature) or --online (the proximity memory), and the workspace from --reach or the mesh.
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "csfa/geometry/aabb.h"
#include "csfa/planner/csfa.h"
#include "csfa/planner/spline_planner.h"

namespace csfa {

struct TriangleMesh;

// The online mode. A hypothesis is dropped when a point already taken lies within r = d / sqrt(2) of
// it: the radius within which an ideal square raster of pitch d covers every surface point, so a
// hypothesis that close adds nothing such a raster would add. A ball, unlike a leaf, does not depend on
// the surface's orientation against the world axes, and a step of length d leaves the ball of its
// start whatever the curvature (the measured chord is ~d(1 + (kappa d)^2 / 8) >= d > r), so no
// curvature bound is needed. The curvature the sensor measures between neighbouring readings is
// reported (planner/online_curvature.h) so the operator can see whether the step suits the part.
constexpr double kOnlineRadiusPerStep = 0.70710678118654752;  // 1 / sqrt(2)

enum class PlannerKind {
  Csfa,    // the paper's Algorithm 2 (planner/csfa.h)
  Spline,  // the global spline-surface raster baseline (planner/spline_planner.h)
};
PlannerKind parsePlannerKind(const std::string& name);  // "csfa" | "spline"; throws ParameterError
std::string toString(PlannerKind kind);

struct PlannerSetup {
  PlannerKind planner = PlannerKind::Csfa;  // csfa (default) or spline
  double step = CsfaOptions().step;         // d, mm; default 3 (CsfaOptions); (0, 1000]
  std::optional<double> kappa;              // max principal curvature for Eq. (3), 1/mm; >= 0, < 2/d
  std::optional<double> leafWidth;          // leaf width w, overrides Eq. (3), mm; [d/100, 100 d]
  bool autoLeaf = false;                    // Eq. (3) with the mesh's robust curvature maximum
                                            // (area-weighted 99.5% quantile of max |k|); needs a mesh;
                                            // excludes kappa; default off
  bool online = false;                      // no curvature input: proximity memory with exclusion
                                            // radius d / sqrt(2); excludes kappa, leaf, auto-leaf and
                                            // memory; default off
  std::optional<Aabb> reach;                // workspace box, mm; default the mesh box grown by
                                            // reachMargin (a scan without a mesh must give it)
  double reachMargin = 50.0;                // mm; default 50; [0, 1e5]
  AliasRule rule = CsfaOptions().rule;      // consuming (default) or literal (see planner/csfa.h)
  std::optional<MemoryBackend> memory;      // default hash (same answers as the paper's octree);
                                            // proximity uses the leaf width as its ball radius
  std::size_t probeBudget = CsfaOptions().probeBudget;  // stop after this many probes; 0 = none
                                                        // (default; literal: 2e7)
  bool recordDropped = false;                           // keep aliased hypotheses (diagnostics, tests)
  ProbeOrder order = CsfaOptions().order;        // lifo (default), scanline or shortest (planner/csfa.h)
  std::optional<Eigen::Vector3d> prefer;         // row direction for scanline/shortest; default none
  bool saddleRows = CsfaOptions().saddleRows;    // shortest: plane-section rows on saddle-shaped ground
                                                 // (CsfaOptions::saddleRows); default on
  bool flatterRows = CsfaOptions().flatterRows;  // shortest: rows turned onto the flatter direction
                                                 // (CsfaOptions::flatterRows); default on
  bool armRows = CsfaOptions().armRows;          // shortest with a robot: rows turned onto the arm's cheaper
                                                 // direction (CsfaOptions::armRows); default off
  bool parallelRows = CsfaOptions().parallelRows;  // shortest: rows parallel to the first row
                                                   // (CsfaOptions::parallelRows); default off
  bool staggerRows = CsfaOptions().staggerRows;    // shortest: staggered rows 1.2 d apart
                                                   // (CsfaOptions::staggerRows); default off
  std::string creaseRetry = "off";                 // crease retries (planner/csfa.h): off (default), on, or
                                                   // auto (on with online, off otherwise). Off by default: on
                                                   // parts with rims every rim probe starts a ladder, whose
                                                   // tilted rungs move the sensor far (path 3-5 x longer)
  std::size_t creaseHalvings = CreaseRetryOptions{}.halvings;  // H, shorter retries; default 2; [0, 6]
  double creaseTilt = CreaseRetryOptions{}.tiltDeg;       // tilt step of the tilted retries, deg; default 30;
                                                          // [0, 80]
  double creaseAperture = CreaseRetryOptions{}.aperture;  // the sensor's footprint radius, mm; default 5
                                                          // (the tri-laser's beam circle); (0, 100]
  std::size_t creaseRefine = CreaseRetryOptions{}.refine;  // N: fine steps d/2^N along a crease line;
                                                           // 0 = none; default 1; [0, 3]
  // The spline baseline only (SplineOptions in planner/spline_planner.h has the meaning and ranges).
  std::optional<Eigen::Vector4d> domain;       // U0,V0,U1,V1 in the start's tangent plane, mm; default the
                                               // workspace's footprint
  SplineForm splineForm = SplineForm::Height;  // height (default) or parametric
  double splineKnotSpan = SplineOptions{}.knotSpan;    // knot spacing, steps; default 3; [1, 50]
  double splineSmoothing = SplineOptions{}.smoothing;  // thin-plate weight / d^2; default 0.01; [0, 1e6]
  std::size_t splineRefitEvery = SplineOptions{}.refitEvery;  // new points per refit; default 3
};

// The fields a user sets, by key (flag "--key" with '_' as '-', run.json "options"), with a help text.
// `f(key, field, help)` is called once per field; front ends bind or serialise through it, so each
// default is written only here, in the struct.
template <class Fields>
void describeFields(PlannerSetup& o, Fields&& f) {
  f("step", o.step, "Step d between neighbouring positions, mm; (0, 1000]");
  f("kappa", o.kappa, "Maximum principal curvature of the part, 1/mm (sets the leaf by Eq. 3)");
  f("leaf", o.leafWidth, "Octree leaf width w, mm (overrides --kappa); [d/100, 100 d]");
  f("auto_leaf", o.autoLeaf,
    "Leaf by Eq. 3 from the mesh's curvature (99.5% area quantile of max |k|, CGAL jet fitting)");
  f("online", o.online,
    "No curvature input: proximity memory with exclusion radius d/sqrt(2) instead of octree leaves");
  f("reach", o.reach,
    "MINX,MINY,MINZ,MAXX,MAXY,MAXZ workspace box, mm (default: the mesh box grown by --reach-margin)");
  f("reach_margin", o.reachMargin, "Default workspace: mesh box grown by this, mm; [0, 1e5]");
  f("alias_rule", o.rule, "consuming (terminates by construction) or literal (Algorithm 2 as printed)");
  f("memory", o.memory,
    "Visited-memory backend: hash (default, fast), octree (PCL, the paper's; same answers) or proximity");
  f("probe_budget", o.probeBudget, "Stop after this many probes (0: none; literal: 2e7)");
  f("order", o.order,
    "Probe order: lifo (Algorithm 2's stack, default), scanline (boustrophedon rows) or shortest (rows "
    "following the frontier; with --robot and no --prefer they run around the robot's base)");
  f("prefer", o.prefer, "DX,DY,DZ: row direction for scanline/shortest, projected into each tangent plane");
  f("arm_rows", o.armRows,
    "Shortest with --robot: rows turn at the first row change when the step across cost the arm less");
  f("parallel_rows", o.parallelRows,
    "Shortest without --prefer: rows kept parallel to the first row on curved ground (level with --robot)");
  f("stagger_rows", o.staggerRows,
    "Shortest: rows 1.2 d apart, each half a step along from the last (no wider gap between rows, a sixth "
    "fewer probes)");
  f("crease_retry", o.creaseRetry,
    "Retry steps with no data shorter, then tilted (creases): off (default), on, or auto (on with --online)");
  f("crease_halvings", o.creaseHalvings, "Crease retries at d/2 ... d/2^N before the tilted ones; [0, 6]");
  f("crease_tilt", o.creaseTilt,
    "Tilted crease retries at +-1, 2, ... times this, degrees (convex to 135, concave to 90; 0: none); [0, "
    "80]");
  f("crease_aperture", o.creaseAperture,
    "Sensor footprint radius the tilted crease retries aim by, mm (the tri-laser's beam radius); (0, 100]");
  f("crease_refine", o.creaseRefine,
    "Crease retries: fine steps of d/2^N along a crease line from a reading near it (0: none); [0, 3]");
  f("planner", o.planner, "csfa (the paper's flood fill) or spline (global B-spline raster baseline)");
  f("domain", o.domain,
    "Spline: U0,V0,U1,V1 scan rectangle in the start's tangent plane, mm (default: the workspace's "
    "footprint)");
  f("spline_form", o.splineForm,
    "Spline: height (h over the start's tangent plane) or parametric (S(u,v) from raster indices)");
  f("spline_knot_span", o.splineKnotSpan, "Spline: knot spacing in steps; [1, 50]");
  f("spline_smoothing", o.splineSmoothing, "Spline: thin-plate smoothing weight, times d^2; [0, 1e6]");
  f("spline_refit_every", o.splineRefitEvery,
    "Spline: refit after this many new points (and at every row end); >= 1");
}

struct ResolvedPlanner {
  CsfaOptions options;          // what the planner runs with
  double cell = 0.0;            // the leaf width, or the exclusion radius of the proximity memory, mm
  std::string cellSource;       // "--leaf", "Eq. (3) with --kappa", "auto: ...", "online: ..."
  std::optional<double> kappa;  // curvature Eq. (3) was given (kappa or auto-leaf), 1/mm
  PlannerKind kind = PlannerKind::Csfa;
  SplineOptions spline;  // the spline planner's options (kind == Spline); options.workspace and
                         // options.step hold the same workspace and step
};

// Checks the combination (one validate for the struct) and resolves it. `mesh` may be null (replay,
// serve): auto-leaf and a default reach then are errors naming the option. Throws ParameterError.
void validate(const PlannerSetup& setup);
ResolvedPlanner resolvePlanner(const PlannerSetup& setup, const TriangleMesh* mesh);
// The planner `resolved` chose, ready for begin().
std::unique_ptr<Planner> makePlanner(const ResolvedPlanner& resolved);

}  // namespace csfa
