#include "csfa/planner/online_curvature.h"

#include <algorithm>
#include <cmath>

namespace csfa {

double chordNormalCurvature(const Eigen::Vector3d& p1, const Eigen::Vector3d& n1, const Eigen::Vector3d& p2,
                            const Eigen::Vector3d& n2) {
  const Eigen::Vector3d dp = p2 - p1;
  const double len2 = dp.squaredNorm();
  if (!(len2 > 0.0)) return 0.0;
  return (n2 - n1).dot(dp) / len2;
}

OnlineCurvatureSummary summarize(const std::vector<double>& k) {
  std::vector<double> a;
  a.reserve(k.size());
  for (double v : k)
    if (std::isfinite(v)) a.push_back(std::abs(v));
  OnlineCurvatureSummary s;
  s.steps = a.size();
  if (a.empty()) return s;
  std::sort(a.begin(), a.end());
  auto quantile = [&](double q) {
    return a[std::min(a.size() - 1, static_cast<std::size_t>(q * (a.size() - 1) + 0.5))];
  };
  s.maxAbs = a.back();
  s.q99Abs = quantile(0.99);
  s.medianAbs = quantile(0.5);
  return s;
}

}  // namespace csfa
