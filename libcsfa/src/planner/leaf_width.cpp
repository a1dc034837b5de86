#include "csfa/planner/leaf_width.h"

#include <cmath>
#include <limits>
#include <string>

#include "csfa/error.h"

namespace csfa {

double leafWidthFlat(double step) { return leafWidthForCurvature(step, 0.0); }

double leafWidthForCurvature(double step, double kappa) {
  if (!(step > 0.0) || !std::isfinite(step))
    throw ParameterError("step", "must be a positive number of mm, got " + formatNumber(step));
  if (!(kappa >= 0.0) || !std::isfinite(kappa))
    throw ParameterError("kappa", "must be a finite curvature >= 0 in 1/mm, got " + formatNumber(kappa));
  const double shrink = 1.0 - kappa * step / 2.0;
  if (!(shrink > 0.0))
    throw ParameterError("kappa", "step " + formatNumber(step) + " mm is too large for curvature " +
                                      formatNumber(kappa) + " 1/mm: Eq. (3) needs step < 2/kappa = " +
                                      formatNumber(maxStepForCurvature(kappa)) + " mm");
  return step * shrink / std::sqrt(3.0);
}

double maxStepForCurvature(double kappa) {
  return kappa > 0.0 ? 2.0 / kappa : std::numeric_limits<double>::infinity();
}

}  // namespace csfa
