#include "planner/internal/surface_fit.h"

#include <BSplCLib.hxx>
#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Geom_BSplineSurface.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <algorithm>
#include <gp_Pnt.hxx>
#include <gp_Vec.hxx>
#include <math_Matrix.hxx>
#include <stdexcept>
#include <vector>

namespace csfa::internal {

namespace {

// One direction's clamped uniform knots: distinct knots with multiplicities, and the flat sequence.
struct Knots {
  TColStd_Array1OfReal distinct;
  TColStd_Array1OfInteger mults;
  TColStd_Array1OfReal flat;
  int degree = 3;
  int poles = 0;
  double lo = 0.0, hi = 1.0;

  Knots(double a, double b, int spans, int p)
      : distinct(1, spans + 1),
        mults(1, spans + 1),
        flat(1, spans + 2 * p + 1),
        degree(p),
        poles(spans + p),
        lo(a),
        hi(b) {
    for (int k = 0; k <= spans; ++k) {
      distinct(k + 1) = a + (b - a) * k / spans;
      mults(k + 1) = (k == 0 || k == spans) ? p + 1 : 1;
    }
    BSplCLib::KnotSequence(distinct, mults, flat);
  }

  // Basis values (and derivatives up to `order`) at t: rows = derivative order, columns = the p + 1
  // non-zero functions starting at 0-based pole index `first`.
  void basis(double t, int order, int& first, Eigen::MatrixXd& out) const {
    math_Matrix m(1, order + 1, 1, degree + 1);
    int firstNonZero = 0;
    BSplCLib::EvalBsplineBasis(order, degree + 1, flat, std::clamp(t, lo, hi), firstNonZero, m);
    first = firstNonZero - 1;
    out.resize(order + 1, degree + 1);
    for (int r = 0; r <= order; ++r)
      for (int c = 0; c <= degree; ++c) out(r, c) = m(r + 1, c + 1);
  }
};

using Ldlt = Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>;

// Eigen's simplicial LDL' with a rank-one update of its factor. Eigen keeps L's strictly lower part
// column by column (rows ascending) on the symbolic pattern analyzePattern found, D apart, the
// elimination tree in m_parent and the fill-reducing permutation in m_P.
class UpdatableLdlt : public Ldlt {
 public:
  // L D L' += weight * g g' for g with `count` non-zeros g[k] at (unpermuted) rows idx[k]. The non-zeros
  // must be pairwise adjacent in the analysed pattern (a clique: one sample's poles), so they lie on one
  // path of the elimination tree and L's structure already holds the update.
  void rankOneUpdate(const int* idx, const double* g, int count, double weight, Eigen::VectorXd& w) {
    const int* perm = m_P.indices().data();
    int j = static_cast<int>(w.size());
    for (int k = 0; k < count; ++k) {
      const int pk = perm[idx[k]];
      w[pk] = g[k];
      j = std::min(j, pk);
    }
    const int* lp = m_matrix.outerIndexPtr();
    const int* li = m_matrix.innerIndexPtr();
    double* lx = m_matrix.valuePtr();
    const int* nnz = m_nonZerosPerCol.data();
    double alpha = weight;
    for (; j >= 0; j = m_parent[j]) {  // the path from the first non-zero to the root
      const double p = w[j];
      w[j] = 0.0;
      if (p == 0.0) continue;
      const double d = m_diag[j], dbar = d + alpha * p * p;
      const double beta = p * alpha / dbar;
      alpha *= d / dbar;
      m_diag[j] = dbar;
      for (int q = lp[j], end = lp[j] + nnz[j]; q < end; ++q) {
        double& wr = w[li[q]];
        wr -= p * lx[q];
        lx[q] += beta * wr;
      }
    }
  }
};

// One sample's rank-one term: weight * g g' over the poles idx.
struct RankOne {
  double weight = 0.0;
  std::vector<int> idx;
  std::vector<double> g;
};

}  // namespace

struct SurfaceFit::State {
  SurfaceFitOptions o;
  Knots ku, kv;
  int n = 0;  // unknowns per coordinate: poles in u times poles in v
  // n x n, all on one pattern (poles whose supports overlap), so the ordering is analysed once.
  Eigen::SparseMatrix<double> normal;   // data part of the normal equations
  Eigen::SparseMatrix<double> bending;  // thin-plate energy (Gauss quadrature, 3 x 3 points per span)
  Eigen::MatrixXd rhs;                  // n x 3
  UpdatableLdlt ldlt;
  bool analysed = false;
  bool factored = false;         // ldlt holds a factorisation of the normal matrix without `pending`
  std::vector<RankOne> pending;  // terms added since (kept only while updateFactor)
  Eigen::VectorXd work;          // n, zero between updates
  SurfaceFitStats stats;
  Eigen::MatrixXd poles;  // n x 3
  std::size_t values = 0;
  Handle(Geom_BSplineSurface) surface;

  explicit State(const SurfaceFitOptions& opt)
      : o(opt), ku(opt.u0, opt.u1, opt.spansU, opt.degree), kv(opt.v0, opt.v1, opt.spansV, opt.degree) {
    n = ku.poles * kv.poles;
    normal = pattern();
    rhs = Eigen::MatrixXd::Zero(n, 3);
    poles = Eigen::MatrixXd::Zero(n, 3);
    buildBending();
  }

  int index(int i, int j) const { return i * kv.poles + j; }

  Eigen::SparseMatrix<double> pattern() const {
    std::vector<Eigen::Triplet<double>> t;
    const int p = o.degree;
    for (int i = 0; i < ku.poles; ++i)
      for (int j = 0; j < kv.poles; ++j)
        for (int a = std::max(0, i - p); a <= std::min(ku.poles - 1, i + p); ++a)
          for (int b = std::max(0, j - p); b <= std::min(kv.poles - 1, j + p); ++b)
            t.emplace_back(index(i, j), index(a, b), 0.0);
    Eigen::SparseMatrix<double> m(n, n);
    m.setFromTriplets(t.begin(), t.end());
    return m;
  }

  // Adds weight * g g^T to `m` (and weight * g target^T to rhs) for g = the tensor basis row combining
  // derivative rows ru of the u basis and rv of the v basis.
  // A sample's term (target given) is also kept for the next factor update.
  void accumulate(Eigen::SparseMatrix<double>& m, int fu, const Eigen::RowVectorXd& bu, int fv,
                  const Eigen::RowVectorXd& bv, double weight, const Eigen::Vector3d* target) {
    const int p = o.degree + 1;
    RankOne t{weight, std::vector<int>(p * p), std::vector<double>(p * p)};
    for (int a = 0; a < p; ++a)
      for (int b = 0; b < p; ++b) {
        t.idx[a * p + b] = index(fu + a, fv + b);
        t.g[a * p + b] = bu(a) * bv(b);
      }
    for (int r = 0; r < p * p; ++r) {
      for (int c = 0; c < p * p; ++c) m.coeffRef(t.idx[r], t.idx[c]) += weight * t.g[r] * t.g[c];
      if (target) rhs.row(t.idx[r]) += weight * t.g[r] * target->transpose();
    }
    if (target && factored && o.updateFactor && o.ridge == 0.0) pending.push_back(std::move(t));
  }

  void buildBending() {
    bending = pattern();
    const double gx[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
    const double gw[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    const double hu = (o.u1 - o.u0) / o.spansU, hv = (o.v1 - o.v0) / o.spansV;
    Eigen::MatrixXd bu, bv;
    int fu = 0, fv = 0;
    for (int su = 0; su < o.spansU; ++su)
      for (int a = 0; a < 3; ++a) {
        ku.basis(o.u0 + hu * (su + 0.5 + 0.5 * gx[a]), 2, fu, bu);
        for (int sv = 0; sv < o.spansV; ++sv)
          for (int b = 0; b < 3; ++b) {
            kv.basis(o.v0 + hv * (sv + 0.5 + 0.5 * gx[b]), 2, fv, bv);
            const double w = gw[a] * gw[b] * 0.25 * hu * hv;
            if (o.degree >= 2) {
              accumulate(bending, fu, bu.row(2), fv, bv.row(0), w, nullptr);        // S_uu
              accumulate(bending, fu, bu.row(1), fv, bv.row(1), 2.0 * w, nullptr);  // S_uv
              accumulate(bending, fu, bu.row(0), fv, bv.row(2), w, nullptr);        // S_vv
            }
          }
      }
  }

  void rebuildSurface() {
    TColgp_Array2OfPnt p(1, ku.poles, 1, kv.poles);
    for (int i = 0; i < ku.poles; ++i)
      for (int j = 0; j < kv.poles; ++j) {
        const auto r = poles.row(index(i, j));
        p(i + 1, j + 1) = gp_Pnt(r(0), r(1), r(2));
      }
    surface = new Geom_BSplineSurface(p, ku.distinct, kv.distinct, ku.mults, kv.mults, o.degree, o.degree);
  }
};

SurfaceFit::SurfaceFit(const SurfaceFitOptions& o) {
  if (!(o.u1 > o.u0 && o.v1 > o.v0)) throw std::invalid_argument("SurfaceFit: empty parameter rectangle");
  if (o.spansU < 1 || o.spansV < 1 || o.spansU > 200 || o.spansV > 200)
    throw std::invalid_argument("SurfaceFit: spans must be in [1, 200]");
  if (o.degree < 1 || o.degree > 5) throw std::invalid_argument("SurfaceFit: degree must be in [1, 5]");
  if (!(o.lambda >= 0.0) || !(o.ridge >= 0.0)) throw std::invalid_argument("SurfaceFit: negative weight");
  state_ = std::make_unique<State>(o);
}

SurfaceFit::~SurfaceFit() = default;
SurfaceFit::SurfaceFit(SurfaceFit&&) noexcept = default;
SurfaceFit& SurfaceFit::operator=(SurfaceFit&&) noexcept = default;

void SurfaceFit::addValue(double u, double v, const Eigen::Vector3d& value, double weight) {
  State& s = *state_;
  Eigen::MatrixXd bu, bv;
  int fu = 0, fv = 0;
  s.ku.basis(u, 0, fu, bu);
  s.kv.basis(v, 0, fv, bv);
  s.accumulate(s.normal, fu, bu.row(0), fv, bv.row(0), weight, &value);
  ++s.values;
}

void SurfaceFit::addDerivatives(double u, double v, const Eigen::Vector3d& du, const Eigen::Vector3d& dv,
                                double weight) {
  State& s = *state_;
  Eigen::MatrixXd bu, bv;
  int fu = 0, fv = 0;
  s.ku.basis(u, 1, fu, bu);
  s.kv.basis(v, 1, fv, bv);
  s.accumulate(s.normal, fu, bu.row(1), fv, bv.row(0), weight, &du);
  s.accumulate(s.normal, fu, bu.row(0), fv, bv.row(1), weight, &dv);
}

std::size_t SurfaceFit::values() const { return state_->values; }

void SurfaceFit::setGraphPoles() {
  State& s = *state_;
  TColStd_Array1OfReal gu(1, s.ku.poles), gv(1, s.kv.poles);
  BSplCLib::BuildSchoenbergPoints(s.o.degree, s.ku.flat, gu);
  BSplCLib::BuildSchoenbergPoints(s.o.degree, s.kv.flat, gv);
  for (int i = 0; i < s.ku.poles; ++i)
    for (int j = 0; j < s.kv.poles; ++j)
      s.poles.row(s.index(i, j)) = Eigen::RowVector3d(gu(i + 1), gv(j + 1), 0.0);
  s.rebuildSurface();
}

void SurfaceFit::solve(const Eigen::Vector3<bool>& fitted) {
  State& s = *state_;
  ++s.stats.solves;
  if (s.factored && s.o.updateFactor && s.o.ridge == 0.0) {
    for (const RankOne& t : s.pending)
      s.ldlt.rankOneUpdate(t.idx.data(), t.g.data(), static_cast<int>(t.idx.size()), t.weight, s.work);
    s.stats.rankOneUpdates += s.pending.size();
    s.pending.clear();
  } else {
    Eigen::SparseMatrix<double> m = s.normal + s.o.lambda * s.bending;
    double scale = 1e-300;
    for (int k = 0; k < s.n; ++k) scale = std::max(scale, m.coeff(k, k));
    for (int k = 0; k < s.n; ++k) m.coeffRef(k, k) += s.o.ridge * scale;
    if (!s.analysed) s.ldlt.analyzePattern(m);
    s.analysed = true;
    s.ldlt.factorize(m);
    if (s.ldlt.info() != Eigen::Success)
      throw std::runtime_error("SurfaceFit: the normal equations are singular");
    ++s.stats.factorisations;
    s.factored = true;
    s.pending.clear();
    s.work = Eigen::VectorXd::Zero(s.n);
  }
  for (int c = 0; c < 3; ++c)
    if (fitted(c)) s.poles.col(c) = s.ldlt.solve(s.rhs.col(c));
  s.rebuildSurface();
}

SurfaceSample SurfaceFit::evaluate(double u, double v) const {
  const State& s = *state_;
  if (s.surface.IsNull()) throw std::logic_error("SurfaceFit: evaluate() before solve()");
  gp_Pnt p;
  gp_Vec du, dv;
  s.surface->D1(std::clamp(u, s.o.u0, s.o.u1), std::clamp(v, s.o.v0, s.o.v1), p, du, dv);
  return {{p.X(), p.Y(), p.Z()}, {du.X(), du.Y(), du.Z()}, {dv.X(), dv.Y(), dv.Z()}};
}

const Eigen::MatrixXd& SurfaceFit::poles() const { return state_->poles; }

SurfaceFitStats SurfaceFit::stats() const { return state_->stats; }

}  // namespace csfa::internal
