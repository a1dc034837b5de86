#pragma once
// Octree leaf width from the step (Section 2). A step of length d must always leave the leaf it starts
// in: the leaf diagonal sqrt(3) w must not exceed the Cartesian length of the step, which on a surface
// of maximal principal curvature kappa shrinks by up to kappa d^2 / 2 (second fundamental form).

namespace csfa {

// Eq. (2), flat surfaces: w = d / sqrt(3).
double leafWidthFlat(double step);

// Eq. (3): w = d (1 - kappa d / 2) / sqrt(3). Throws ParameterError when the step or kappa is not
// finite / negative, or when kappa d >= 2 (no positive leaf width exists: reduce the step).
double leafWidthForCurvature(double step, double kappa);

// The step above which Eq. (3) has no positive solution: 2 / kappa (infinite for kappa = 0).
double maxStepForCurvature(double kappa);

}  // namespace csfa
