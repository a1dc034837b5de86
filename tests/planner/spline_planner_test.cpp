// The spline-surface baseline: its B-spline fit (an exact patch, a plane extrapolated), the planner on
// the flat plate and the pipe against CSFA, and its bad inputs.
#include "csfa/planner/spline_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/scan/simulated_scan.h"
#include "planner/internal/surface_fit.h"

namespace csfa {
namespace {

using internal::SurfaceFit;
using internal::SurfaceFitOptions;

// A bicubic polynomial patch: degree 3 in u and in v, so inside every bicubic spline space.
double bicubic(double u, double v) {
  const double a = u / 60.0, b = v / 40.0;
  return 8.0 * a * a * a * b - 5.0 * a * b * b * b + 3.0 * a * a * b * b + 2.0 * a - 4.0 * b * b +
         1.5 * a * a * a * b * b * b;
}

SurfaceFitOptions patchOptions() {
  SurfaceFitOptions o;
  o.u0 = 0.0, o.u1 = 60.0, o.v0 = 0.0, o.v1 = 40.0;
  o.spansU = 5, o.spansV = 4;
  o.lambda = 0.0;
  return o;
}

TEST(SurfaceFit, BicubicPatchOnAGridIsReproduced) {
  for (const bool graph : {true, false}) {
    SurfaceFit fit(patchOptions());
    for (int i = 0; i <= 30; ++i)
      for (int j = 0; j <= 20; ++j) {
        const double u = 2.0 * i, v = 2.0 * j;
        // The parametric form fits all three coordinates: a bent copy of the patch in space.
        const Eigen::Vector3d value =
            graph ? Eigen::Vector3d(u, v, bicubic(u, v))
                  : Eigen::Vector3d(u + 0.1 * v, v - 0.2 * bicubic(u, v), bicubic(u, v));
        fit.addValue(u, v, value);
      }
    if (graph) fit.setGraphPoles();
    fit.solve(graph ? Eigen::Vector3<bool>(false, false, true) : Eigen::Vector3<bool>(true, true, true));
    const double size = std::hypot(60.0, 40.0);
    double worst = 0.0;
    for (int i = 0; i <= 47; ++i)
      for (int j = 0; j <= 31; ++j) {
        const double u = 60.0 * i / 47.0, v = 40.0 * j / 31.0;
        const Eigen::Vector3d want =
            graph ? Eigen::Vector3d(u, v, bicubic(u, v))
                  : Eigen::Vector3d(u + 0.1 * v, v - 0.2 * bicubic(u, v), bicubic(u, v));
        worst = std::max(worst, (fit.evaluate(u, v).value - want).norm());
      }
    EXPECT_LE(worst, 1e-6 * size) << (graph ? "height" : "parametric");
  }
}

TEST(SurfaceFit, DerivativesMatchFiniteDifferences) {
  SurfaceFit fit(patchOptions());
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 20; ++j)
      fit.addValue(2.0 * i, 2.0 * j, {2.0 * i, 2.0 * j, bicubic(2.0 * i, 2.0 * j)});
  fit.setGraphPoles();
  fit.solve({false, false, true});
  const double h = 1e-4, u = 23.7, v = 11.3;
  const internal::SurfaceSample s = fit.evaluate(u, v);
  EXPECT_NEAR(s.du(2), (bicubic(u + h, v) - bicubic(u - h, v)) / (2 * h), 1e-6);
  EXPECT_NEAR(s.dv(2), (bicubic(u, v + h) - bicubic(u, v - h)) / (2 * h), 1e-6);
  EXPECT_NEAR(s.du(0), 1.0, 1e-9);  // the graph's poles sit at the Greville abscissae: x = u
}

TEST(SurfaceFit, PlaneExtrapolatedFromACornerStaysAPlane) {
  // Data only in [0, 10]^2 of a 100 x 100 rectangle; with smoothing on, the least-bending continuation
  // of a plane is the plane, up to the far corner.
  SurfaceFitOptions o;
  o.u1 = 100.0, o.v1 = 100.0, o.spansU = 10, o.spansV = 10, o.lambda = 0.09;
  SurfaceFit fit(o);
  auto plane = [](double u, double v) { return 0.3 * u - 0.2 * v + 5.0; };
  for (int i = 0; i <= 5; ++i)
    for (int j = 0; j <= 5; ++j) fit.addValue(2.0 * i, 2.0 * j, {2.0 * i, 2.0 * j, plane(2.0 * i, 2.0 * j)});
  fit.setGraphPoles();
  fit.solve({false, false, true});
  for (const auto& [u, v] :
       {std::pair{100.0, 100.0}, std::pair{100.0, 0.0}, std::pair{0.0, 100.0}, std::pair{55.0, 70.0}})
    EXPECT_NEAR(fit.evaluate(u, v).value(2), plane(u, v), 1e-6 * 100.0) << u << "," << v;
}

TEST(SurfaceFit, SmoothingPullsAwayFromAnExactCurvedFit) {
  // The smoothing term is live: on the curved patch, a large weight must cost accuracy.
  SurfaceFitOptions o = patchOptions();
  o.lambda = 1e4;
  SurfaceFit fit(o);
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 20; ++j)
      fit.addValue(2.0 * i, 2.0 * j, {2.0 * i, 2.0 * j, bicubic(2.0 * i, 2.0 * j)});
  fit.setGraphPoles();
  fit.solve({false, false, true});
  EXPECT_GT(std::abs(fit.evaluate(30.0, 20.0).value(2) - bicubic(30.0, 20.0)), 1e-3);
}

// The refit that updates the factorisation by each new sample's rank-one terms against a full
// factorisation of the same normal equations, on scattered noisy samples of a wavy surface added in
// batches of three as a scan adds them, compared after every batch. Both are direct solves of one
// system and differ by rounding only (about 1e-13 of the largest pole here, 1e-16 times the condition
// number); 1e-8 leaves room for other compilers and still fails on a term missed or applied to the wrong
// pole, which changes the fit at the data.
TEST(SurfaceFit, UpdatedFactorisationMatchesAFullResolve) {
  SurfaceFitOptions o;
  o.u1 = 120.0, o.v1 = 90.0, o.spansU = 14, o.spansV = 10, o.lambda = 0.09;
  for (const bool graph : {true, false}) {
    SurfaceFitOptions direct = o;
    direct.updateFactor = false;
    SurfaceFit updated(o), full(direct);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> uu(0.0, 120.0), vv(0.0, 90.0), noise(-0.01, 0.01);
    auto f = [](double u, double v) { return 6.0 * std::sin(u / 17.0) * std::cos(v / 23.0) + 0.05 * u; };
    auto add = [&](SurfaceFit& fit, double u, double v, double e) {
      const Eigen::Vector3d value =
          graph ? Eigen::Vector3d(u, v, f(u, v) + e) : Eigen::Vector3d(u + 0.1 * f(u, v), v, f(u, v) + e);
      fit.addValue(u, v, value);
      const double fu = (f(u + 1e-5, v) - f(u - 1e-5, v)) / 2e-5,
                   fv = (f(u, v + 1e-5) - f(u, v - 1e-5)) / 2e-5;
      fit.addDerivatives(u, v, {1.0, 0.0, fu}, {0.0, 1.0, fv}, 9.0);
    };
    const Eigen::Vector3<bool> mask =
        graph ? Eigen::Vector3<bool>(false, false, true) : Eigen::Vector3<bool>(true, true, true);
    for (SurfaceFit* fit : {&updated, &full}) {
      add(*fit, 60.0, 45.0, 0.0);
      if (graph) fit->setGraphPoles();
      fit->solve(mask);
    }
    double worst = 0.0;
    for (int batch = 0; batch < 150; ++batch) {
      for (int k = 0; k < 3; ++k) {
        const double u = uu(rng), v = vv(rng), e = noise(rng);
        add(updated, u, v, e);
        add(full, u, v, e);
      }
      updated.solve(mask);
      full.solve(mask);
      const double size = full.poles().cwiseAbs().maxCoeff();
      worst = std::max(worst, (updated.poles() - full.poles()).cwiseAbs().maxCoeff() / size);
    }
    EXPECT_LE(worst, 1e-8) << graph;
    EXPECT_EQ(full.stats().factorisations, full.stats().solves);
    EXPECT_EQ(updated.stats().factorisations, 1u) << graph;  // every refit after the first updated
    EXPECT_EQ(updated.stats().rankOneUpdates, 150u * 3u * 3u) << graph;
  }
}

SimulatedScanOptions splineScan(SplineForm form, double step) {
  SimulatedScanOptions o;
  o.planner = PlannerKind::Spline;
  o.splineForm = form;
  o.step = step;
  return o;
}

TEST(SplinePlanner, CoversTheFlatPlateWithARaster) {
  const TriangleMesh plate = meshes::makePiece("flat_plate");
  for (const SplineForm form : {SplineForm::Height, SplineForm::Parametric}) {
    const SimulatedScan s = simulateScan(plate, splineScan(form, 5.0));
    EXPECT_GE(s.coverage.coverage, 0.999) << toString(form);
    EXPECT_LE(s.coverage.largestGap, 5.0) << toString(form);
    // A raster from the start outwards: every move is one step except the (at most three) jumps back
    // to the start between the quadrants about it, and every target lies one step from an earlier one.
    const auto records = s.scan.probeRecords();
    const std::vector<ProbeRecord> probes(records.begin(), records.end());
    std::size_t steps = 0;
    for (std::size_t k = 1; k < probes.size(); ++k) {
      if (std::abs((probes[k].target - probes[k - 1].target).norm() - 5.0) < 0.05) ++steps;
      double nearest = 1e300;
      for (std::size_t m = 0; m < k; ++m)
        nearest = std::min(nearest, (probes[k].target - probes[m].target).norm());
      ASSERT_LT(nearest, 5.05) << toString(form) << ": probe " << k << " is not beside an earlier one";
    }
    EXPECT_GE(steps + 3, probes.size() - 1) << toString(form);
    EXPECT_LE(s.path.rearrangements, 3u) << toString(form);
    ASSERT_TRUE(s.accuracy);
    EXPECT_LE(s.accuracy->pointErrorMm.p99, 0.05) << toString(form);
  }
}

TEST(SplinePlanner, FailsToWrapThePipeWithoutCrashing) {
  const TriangleMesh pipe = meshes::makePiece("pipe_with_hole");
  SimulatedScanOptions csfa;
  csfa.step = 5.0;
  csfa.online = true;
  const double reference = simulateScan(pipe, csfa).coverage.coverage;
  ASSERT_GE(reference, 0.99);
  for (const SplineForm form : {SplineForm::Height, SplineForm::Parametric}) {
    const SimulatedScan s = simulateScan(pipe, splineScan(form, 5.0));
    // It cannot wrap: a region wider than ten steps (the pipe's far side) stays unmeasured, and the
    // coverage stays well below CSFA's (height form about 0.46, parametric about 0.72 at d = 5 mm).
    EXPECT_LT(s.coverage.coverage, reference - 0.2) << toString(form);
    EXPECT_GT(s.coverage.largestGap, 10.0 * 5.0) << toString(form);
    EXPECT_GT(s.scan.boundaryProbes, 0u) << toString(form);
    EXPECT_FALSE(s.scan.points.empty()) << toString(form);
  }
}

TEST(SplinePlanner, SameInputsGiveTheSameScan) {
  const TriangleMesh plate = meshes::makePiece("aerofoil");
  const SimulatedScan a = simulateScan(plate, splineScan(SplineForm::Parametric, 6.0));
  const SimulatedScan b = simulateScan(plate, splineScan(SplineForm::Parametric, 6.0));
  ASSERT_EQ(a.scan.points.size(), b.scan.points.size());
  for (std::size_t i = 0; i < a.scan.points.size(); ++i) EXPECT_EQ(a.scan.points[i], b.scan.points[i]);
}

std::string optionOf(const Eigen::Vector4d& domain, double step) {
  SplineOptions o;
  o.step = step;
  o.workspace = {Eigen::Vector3d(-50, -50, -10), Eigen::Vector3d(50, 50, 10)};
  o.domain = domain;
  try {
    SplinePlanner p(o);
    p.begin({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()});
  } catch (const ParameterError& e) {
    return e.option();
  }
  return "";
}

TEST(SplinePlanner, BadDomainsAndStepsNameTheirOption) {
  EXPECT_EQ(optionOf({-10, -10, -10, 10}, 3.0), "domain");  // empty
  EXPECT_EQ(optionOf({10, -10, -10, 10}, 3.0), "domain");   // inverted
  EXPECT_EQ(optionOf({-60, -10, 10, 10}, 3.0), "domain");   // beyond the workspace
  EXPECT_EQ(optionOf({5, 5, 10, 10}, 3.0), "domain");       // misses the start
  EXPECT_EQ(optionOf({-2, -10, 2, 10}, 5.0), "step");       // step larger than the domain
  EXPECT_EQ(optionOf({-10, -10, 10, 10}, 3.0), "");         // a good one
  EXPECT_EQ(optionOf({-50, -50, 50, 50}, 3.0), "");         // the footprint itself
}

}  // namespace
}  // namespace csfa
