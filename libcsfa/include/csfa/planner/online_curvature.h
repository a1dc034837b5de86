#pragma once
// Curvature from what the sensor has already measured, with no mesh and no operator input. Two
// neighbouring readings (p1, n1) and (p2, n2) give the normal curvature along the chord by Rodrigues'
// formula along the chord: kappa_n = (n2 - n1) . (p2 - p1) / |p2 - p1|^2. Sign: positive where the
// surface bends away from its sensor-side normal (a sphere seen from outside), negative for a bowl seen
// from inside.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace csfa {

// Normal curvature along the chord from (p1, n1) to (p2, n2), 1/mm; 0 when the points coincide.
double chordNormalCurvature(const Eigen::Vector3d& p1, const Eigen::Vector3d& n1, const Eigen::Vector3d& p2,
                            const Eigen::Vector3d& n2);

struct OnlineCurvatureSummary {
  std::size_t steps = 0;   // parent-child pairs measured
  double maxAbs = 0.0;     // max |kappa_n|, 1/mm
  double q99Abs = 0.0;     // 99% quantile of |kappa_n|, 1/mm (robust to one noisy pair)
  double medianAbs = 0.0;  // 1/mm
};

// Summary of per-step curvatures (NaN entries, e.g. the start point's, are ignored).
OnlineCurvatureSummary summarize(const std::vector<double>& stepCurvatures);

}  // namespace csfa
