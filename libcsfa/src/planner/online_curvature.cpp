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
  // The order statistics a sort would give, by selection (O(n): a scale scan has 10^7 steps). The
  // median's rank is at most the 0.99 quantile's, so it is selected among the values before that one.
  auto rank = [&](double q) {
    return std::min(a.size() - 1, static_cast<std::size_t>(q * (a.size() - 1) + 0.5));
  };
  const auto at = [&](std::size_t i) { return a.begin() + static_cast<std::ptrdiff_t>(i); };
  const std::size_t q99 = rank(0.99), median = rank(0.5);
  s.maxAbs = *std::max_element(a.begin(), a.end());
  std::nth_element(a.begin(), at(q99), a.end());
  s.q99Abs = a[q99];
  std::nth_element(a.begin(), at(median), at(q99));
  s.medianAbs = a[median];
  return s;
}

}  // namespace csfa
