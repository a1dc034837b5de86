// The spline baseline's refit (planner/spline_planner.h): rank-one updates of the last factorisation
// by the new samples against a full factorisation at every refit, in the same process on the same samples.
// The workload is the planner's pattern on its largest knot grid (40 x 40 spans, 1849 poles per coordinate):
// a height field sampled along boustrophedon rows at d = 3 mm, each sample a value and its slopes, a refit
// after every third sample and at every row end.
//   build/bin/csfa_spline_bench
#include <benchmark/benchmark.h>

#include <cmath>

#include "planner/internal/surface_fit.h"

namespace csfa::bench {
namespace {

constexpr double kSide = 360.0, kStep = 3.0;
constexpr int kRows = 4;  // rows of 121 samples

double height(double u, double v) { return 25.0 * std::sin(u / 70.0) * std::cos(v / 90.0) + 0.1 * u; }

void refitBench(benchmark::State& state, bool updated) {
  internal::SurfaceFitOptions o;
  o.u0 = o.v0 = -kSide / 2, o.u1 = o.v1 = kSide / 2;
  o.spansU = o.spansV = 40;
  o.lambda = 0.01 * kStep * kStep;
  o.updateFactor = updated;
  internal::SurfaceFitStats stats;
  for (auto _ : state) {
    internal::SurfaceFit fit(o);
    fit.addValue(0.0, 0.0, Eigen::Vector3d::Zero());
    fit.addDerivatives(0.0, 0.0, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), kStep * kStep);
    fit.setGraphPoles();
    fit.solve({false, false, true});
    const int n = static_cast<int>(kSide / kStep) + 1;
    int since = 0;
    for (int j = 0; j < kRows; ++j) {
      for (int r = 0; r < n; ++r) {
        const int i = j % 2 == 0 ? r : n - 1 - r;
        const double u = o.u0 + i * kStep, v = j * kStep, h = 1e-5;
        fit.addValue(u, v, {u, v, height(u, v)});
        fit.addDerivatives(u, v, {1.0, 0.0, (height(u + h, v) - height(u - h, v)) / (2 * h)},
                           {0.0, 1.0, (height(u, v + h) - height(u, v - h)) / (2 * h)}, kStep * kStep);
        if (++since == 3) fit.solve({false, false, true}), since = 0;
      }
      if (since > 0) fit.solve({false, false, true}), since = 0;
    }
    benchmark::DoNotOptimize(fit.evaluate(10.0, 5.0));
    stats = fit.stats();
  }
  state.counters["refits"] = static_cast<double>(stats.solves);
  state.counters["factorisations"] = static_cast<double>(stats.factorisations);
  state.counters["rank_one_updates"] = static_cast<double>(stats.rankOneUpdates);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * stats.solves));
  state.SetLabel("items = refits");
}
BENCHMARK_CAPTURE(refitBench, SplineRefit_FullFactorisation, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(refitBench, SplineRefit_UpdatedFactor, true)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace csfa::bench

BENCHMARK_MAIN();
