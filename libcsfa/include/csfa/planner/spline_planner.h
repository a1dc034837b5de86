#pragma once
// The spline-surface baseline the paper's introduction sets CSFA against (its refs. [7-9], [11]): the
// operator gives a start placement and a scan rectangle in the start's tangent plane; the planner
// rasters the rectangle at pitch d in boustrophedon rows, and predicts each target (position and normal)
// from one global tensor-product B-spline fitted by least squares, with a thin-plate smoothing term, to
// every point measured so far and extrapolated beyond them. A target that gives no data is a boundary
// probe and the raster goes on: the method has no notion of where the surface continues other than the
// spline, which is what holes, closed parts and walls defeat.
//
// Raster order: outwards from the start, as an operator who starts at a corner of the rectangle would
// raster it. The grid is split into the four quadrants about the start's node, and each is rastered in
// boustrophedon rows from the start's corner outwards, so every target is predicted one step from
// measured data (or from the start), never across an unmeasured stretch of the domain. A start at a
// corner gives one plain raster; a start inside gives three jumps back to it.
//
// Refitting is incremental: after every `refitEvery` new points and at every row end. A fit only per
// row would predict the whole first row from the start's tangent plane and every row from data one row
// back; refitting within the row lets the prediction follow the surface along the row. A refit does not
// factorise the normal equations again: it updates the last factorisation by the new points' rank-one
// terms and solves once (the same solution up to rounding; planner/internal/surface_fit.h).
//
// Frame: (e1, e2, n0) = tangentFrame(N1) at the start P1 (geometry/tangent_frame.h); a raster node
// (u, v) in mm is P1 + u e1 + v e2 on the reference plane.
#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "csfa/geometry/aabb.h"
#include "csfa/planner/planner.h"

namespace csfa {

enum class SplineForm {
  Height,      // h(u, v) along N1 over the reference plane (the classical form)
  Parametric,  // S(u, v) in R^3, (u, v) = the raster node's indices times d
};
SplineForm parseSplineForm(const std::string& name);  // "height" | "parametric"; throws ParameterError
std::string toString(SplineForm form);

struct SplineOptions {
  double step = 3.0;                      // raster pitch d, mm; default 3; (0, 1000]
  Aabb workspace;                         // reach: targets outside are skipped; required, non-empty
  std::optional<Eigen::Vector4d> domain;  // U0,V0,U1,V1 in the start's tangent frame, mm; must hold
                                          // the start (0, 0) and lie within the workspace's footprint
                                          // in that plane (the default)
  SplineForm form = SplineForm::Height;   // height (default) or parametric
  double knotSpan = 3.0;                  // knot spacing in raster steps; default 3; [1, 50]; grown
                                          // so that no direction has more than 40 spans
  double smoothing = 0.01;                // thin-plate weight lambda = smoothing * d^2 against one
                                          // sample per d^2; dimensionless; default 0.01; [0, 1e6]
  std::size_t refitEvery = 3;             // new points between refits (and at every row end); [1, 1e6]
  std::size_t probeBudget = 0;            // stop after this many probes; 0 = none
};
void validate(const SplineOptions& options);  // throws ParameterError naming the option

class SplinePlanner final : public Planner {
 public:
  explicit SplinePlanner(const SplineOptions& options);  // validates; begin() must follow
  ~SplinePlanner() override;
  SplinePlanner(SplinePlanner&&) noexcept;
  SplinePlanner& operator=(SplinePlanner&&) noexcept;

  // Sets the frame and the raster; throws ParameterError ("domain", "step", "start") when the domain
  // is empty, inverted, misses the start, exceeds the workspace footprint or is smaller than a step.
  void begin(const Hypothesis& first) override;
  std::optional<Hypothesis> next() override;
  void putBack(const std::vector<Hypothesis>& aside) override;
  void report(const Hypothesis& h, const SensorPose& pose,
              const std::optional<Measurement>& reading) override;
  std::size_t openTargets() const override;  // raster nodes not yet offered
  const ScanResult& result() const override;
  ScanResult takeResult() override;
  void streamProbes(const ProbeStreamOptions& options) override;

  Eigen::Vector4d domain() const;  // the rectangle in use (after begin), mm

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace csfa
