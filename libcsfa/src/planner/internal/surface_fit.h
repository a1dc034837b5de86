#pragma once
// Least-squares fit of a clamped tensor-product B-spline over a rectangle [u0,u1] x [v0,v1] to
// scattered samples of a vector-valued function f(u, v) in R^3, with a thin-plate smoothing term.
//
//   minimise  sum_i w_i |S(u_i, v_i) - f_i|^2 + sum_j g_j (|S_u - a_j|^2 + |S_v - b_j|^2) (u_j, v_j)
//             + lambda * integral over the rectangle of |S_uu|^2 + 2 |S_uv|^2 + |S_vv|^2
//
// The basis, its derivatives (OpenCASCADE BSplCLib::EvalBsplineBasis) and the evaluation of the fitted
// surface (Geom_BSplineSurface::D1) come from OpenCASCADE; the normal equations are accumulated here and
// solved with Eigen's sparse LDLT. Every sample adds rank-one terms w g g' to the normal matrix whose
// 16 non-zeros lie on the matrix's fixed pattern, and the thin-plate part is constant, so after the
// first factorisation a refit updates the factor L D L' by those rank-one terms along the elimination
// tree (Gill, Golub, Murray and Saunders' method C1 in Davis and Hager's sparse form) instead of
// factorising again: the same solution up to rounding, at a cost of the columns on one tree path per
// term instead of the whole factorisation. Linear functions have zero thin-plate energy and are
// reproduced exactly by the spline space, so away from the data the fit continues as the least-bending
// (thin-plate) extrapolation: a plane stays a plane. The thin-plate null space (linear functions) must be
// pinned by the data: three non-collinear points, or one point with its derivatives.
#include <Eigen/Core>
#include <cstddef>
#include <memory>

namespace csfa::internal {

struct SurfaceFitOptions {
  double u0 = 0.0, u1 = 1.0, v0 = 0.0, v1 = 1.0;  // parameter rectangle; u1 > u0, v1 > v0
  int spansU = 4, spansV = 4;                     // uniform knot spans per direction; [1, 200]
  int degree = 3;                                 // polynomial degree in u and v; [1, 5]
  double lambda = 0.0;                            // thin-plate weight (units of value^2 / energy); >= 0
  double ridge = 0.0;  // diagonal shift, times the largest diagonal entry, for a system the data do not pin;
                       // it biases the fit towards 0 (a plane extrapolated bends), so off by default
  bool updateFactor = true;  // refits update the last factorisation by the new samples (default);
                             // false: factorise the whole normal matrix at every solve. A ridge > 0
                             // always refactorises (its shift follows the largest diagonal entry)
};

struct SurfaceFitStats {
  std::size_t solves = 0;          // solve() calls
  std::size_t factorisations = 0;  // numeric factorisations of the normal matrix
  std::size_t rankOneUpdates = 0;  // samples' rank-one terms applied to a factorisation
};

struct SurfaceSample {
  Eigen::Vector3d value;  // S(u, v)
  Eigen::Vector3d du;     // dS/du
  Eigen::Vector3d dv;     // dS/dv
};

// Accumulates samples and solves; evaluation is valid after solve(). Coordinates not listed in
// `fitted` (solve's mask) keep the poles set by setFixedPoles (the height form fixes x and y).
class SurfaceFit {
 public:
  explicit SurfaceFit(const SurfaceFitOptions& options);  // throws std::invalid_argument
  ~SurfaceFit();
  SurfaceFit(SurfaceFit&&) noexcept;
  SurfaceFit& operator=(SurfaceFit&&) noexcept;

  void addValue(double u, double v, const Eigen::Vector3d& value, double weight = 1.0);
  void addDerivatives(double u, double v, const Eigen::Vector3d& du, const Eigen::Vector3d& dv,
                      double weight);
  std::size_t values() const;  // value samples added so far
  // Poles at the Greville abscissae with the given coordinates (u, v, 0): S(u, v) = (u, v, h(u, v)).
  void setGraphPoles();
  // Solves for the coordinates whose mask entry is true (others keep their poles).
  void solve(const Eigen::Vector3<bool>& fitted = Eigen::Vector3<bool>(true, true, true));
  SurfaceSample evaluate(double u, double v) const;  // clamps (u, v) to the rectangle
  // The poles, n x 3, row i * (poles in v) + j for pole (i, j); the last solve's.
  const Eigen::MatrixXd& poles() const;
  SurfaceFitStats stats() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace csfa::internal
