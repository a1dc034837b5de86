#include "csfa/planner/spline_planner.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <utility>
#include <vector>

#include "csfa/error.h"
#include "csfa/geometry/tangent_frame.h"
#include "csfa/planner/online_curvature.h"
#include "planner/internal/surface_fit.h"

namespace csfa {

SplineForm parseSplineForm(const std::string& name) {
  if (name == "height") return SplineForm::Height;
  if (name == "parametric") return SplineForm::Parametric;
  throw ParameterError("spline_form", "must be height or parametric, got '" + name + "'");
}

std::string toString(SplineForm form) { return form == SplineForm::Height ? "height" : "parametric"; }

void validate(const SplineOptions& o) {
  if (!(o.step > 0.0 && o.step <= 1000.0))
    throw ParameterError("step", "must be in (0, 1000] mm, got " + formatNumber(o.step));
  if (o.workspace.empty()) throw ParameterError("reach", "the workspace box is empty");
  if (o.domain && !o.domain->allFinite())
    throw ParameterError("domain", "must be four finite numbers U0,V0,U1,V1");
  if (o.domain && !((*o.domain)(2) > (*o.domain)(0) && (*o.domain)(3) > (*o.domain)(1)))
    throw ParameterError("domain", "is empty or inverted: need U0 < U1 and V0 < V1");
  if (!(o.knotSpan >= 1.0 && o.knotSpan <= 50.0))
    throw ParameterError("knot_span", "must be in [1, 50] steps, got " + formatNumber(o.knotSpan));
  if (!(o.smoothing >= 0.0 && o.smoothing <= 1e6))
    throw ParameterError("smoothing", "must be in [0, 1e6], got " + formatNumber(o.smoothing));
  if (o.refitEvery < 1 || o.refitEvery > 1000000) throw ParameterError("refit_every", "must be in [1, 1e6]");
}

namespace {

constexpr int kMaxSpans = 40;  // per direction: keeps the dense normal equations below ~30 MB

// A node handed out by next() and not yet reported: the parametric form fits the reading at its node.
struct Pending {
  Hypothesis h;
  Eigen::Vector2d uv;
};

}  // namespace

struct SplinePlanner::State {
  SplineOptions o;
  ScanResult result;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), e1 = Eigen::Vector3d::UnitX(),
                  e2 = Eigen::Vector3d::UnitY(), n0 = Eigen::Vector3d::UnitZ();
  Eigen::Vector4d domain = Eigen::Vector4d::Zero();
  std::size_t nu = 0, nv = 0, cursor = 0;                  // raster size and the next node in raster order
  std::vector<std::pair<std::size_t, std::size_t>> order;  // raster order: node (i, j) of the grid
  std::vector<bool> rowStarts;                             // order[k] begins a row
  std::unique_ptr<internal::SurfaceFit> fit;
  std::size_t sinceFit = 0;  // points added since the last solve
  std::deque<Pending> aside, pending;
  bool begun = false;

  Eigen::Vector2d node(std::size_t k) const {
    const auto [i, j] = order[k];
    return {domain(0) + static_cast<double>(i) * o.step, domain(1) + static_cast<double>(j) * o.step};
  }

  // The raster grows from the start's node outwards: the grid's four quadrants about that node, each
  // rastered in boustrophedon rows from the start's corner, so every row after a quadrant's first lies
  // one step beside measured data (a start at a corner of the domain makes this one plain raster).
  void makeOrder() {
    const auto nearest = [&](double lo, std::size_t n) {
      return static_cast<long>(std::clamp(std::lround(-lo / o.step), 0L, static_cast<long>(n) - 1));
    };
    const long i0 = nearest(domain(0), nu), j0 = nearest(domain(1), nv);
    const long nU = static_cast<long>(nu), nV = static_cast<long>(nv);
    order.clear();
    rowStarts.clear();
    for (const long sj : {1L, -1L}) {
      for (const long si : {1L, -1L}) {
        const long jFirst = sj > 0 ? j0 : j0 - 1, jEnd = sj > 0 ? nV : -1;
        const long iFirst = si > 0 ? i0 : i0 - 1, iEnd = si > 0 ? nU : -1;
        bool outwards = true;
        for (long j = jFirst; j != jEnd && iFirst != iEnd; j += sj, outwards = !outwards) {
          const std::size_t rowBegin = order.size();
          for (long i = iFirst; i != iEnd; i += si)
            order.emplace_back(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
          if (!outwards) std::reverse(order.begin() + static_cast<std::ptrdiff_t>(rowBegin), order.end());
          rowStarts.resize(order.size(), false);
          rowStarts[rowBegin] = true;
        }
      }
    }
  }

  Eigen::Vector2d project(const Eigen::Vector3d& p) const { return {e1.dot(p - origin), e2.dot(p - origin)}; }

  // The workspace box's footprint in the reference plane: the bounding rectangle of its 8 corners.
  Eigen::Vector4d footprint() const {
    Eigen::Vector4d r(1e300, 1e300, -1e300, -1e300);
    for (int c = 0; c < 8; ++c) {
      const Aabb& w = o.workspace;
      const Eigen::Vector3d p((c & 1) ? w.max.x() : w.min.x(), (c & 2) ? w.max.y() : w.min.y(),
                              (c & 4) ? w.max.z() : w.min.z());
      const Eigen::Vector2d uv = project(p);
      r.head<2>() = r.head<2>().cwiseMin(uv);
      r.tail<2>() = r.tail<2>().cwiseMax(uv);
    }
    return r;
  }

  void checkDomain(const Eigen::Vector4d& fp) const {
    const Eigen::Vector4d& d = domain;
    const double tol = 1e-9 * std::max(1.0, fp.cwiseAbs().maxCoeff());
    if (d(0) < fp(0) - tol || d(1) < fp(1) - tol || d(2) > fp(2) + tol || d(3) > fp(3) + tol)
      throw ParameterError("domain", "exceeds the workspace's footprint in the start's tangent plane (" +
                                         formatNumber(fp(0)) + "," + formatNumber(fp(1)) + "," +
                                         formatNumber(fp(2)) + "," + formatNumber(fp(3)) + " mm)");
    if (!(d(0) <= 0.0 && d(2) >= 0.0 && d(1) <= 0.0 && d(3) >= 0.0))
      throw ParameterError("domain", "must contain the start, which is (0,0) in its own tangent plane");
    if (o.step > d(2) - d(0) || o.step > d(3) - d(1))
      throw ParameterError("step", "is larger than the domain (" + formatNumber(d(2) - d(0)) + " x " +
                                       formatNumber(d(3) - d(1)) +
                                       " mm): the raster would have one row or column");
  }

  void makeFit() {
    internal::SurfaceFitOptions f;
    f.u0 = domain(0), f.v0 = domain(1), f.u1 = domain(2), f.v1 = domain(3);
    const double span = o.knotSpan * o.step;
    f.spansU = std::clamp(static_cast<int>(std::ceil((f.u1 - f.u0) / span - 1e-9)), 1, kMaxSpans);
    f.spansV = std::clamp(static_cast<int>(std::ceil((f.v1 - f.v0) / span - 1e-9)), 1, kMaxSpans);
    f.lambda = o.smoothing * o.step * o.step;
    fit = std::make_unique<internal::SurfaceFit>(f);
    if (o.form == SplineForm::Height) fit->setGraphPoles();
  }

  // One measured point into the fit: the height form at its own projection, with its slope; the
  // parametric form at the node it was targeted from.
  void addToFit(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Eigen::Vector2d& nodeUv) {
    const double gradWeight = o.step * o.step;  // slope residuals count as height residuals over one step
    if (o.form == SplineForm::Height) {
      const Eigen::Vector2d uv = project(p);
      fit->addValue(uv(0), uv(1), {uv(0), uv(1), n0.dot(p - origin)});
      const double nw = n.dot(n0);
      if (nw > 0.2)  // steeper than ~78 degrees the slope is too large to constrain a height field
        fit->addDerivatives(uv(0), uv(1), {1.0, 0.0, -n.dot(e1) / nw}, {0.0, 1.0, -n.dot(e2) / nw},
                            gradWeight);
    } else {
      fit->addValue(nodeUv(0), nodeUv(1), p);
    }
    ++sinceFit;
  }

  void refit() {
    fit->solve(o.form == SplineForm::Height ? Eigen::Vector3<bool>(false, false, true)
                                            : Eigen::Vector3<bool>(true, true, true));
    sinceFit = 0;
  }

  // The spline's prediction at node uv: the surface point and its unit normal on N1's side.
  Hypothesis predict(const Eigen::Vector2d& uv) const {
    const internal::SurfaceSample s = fit->evaluate(uv(0), uv(1));
    Hypothesis h;
    if (o.form == SplineForm::Height) {
      h.point = origin + uv(0) * e1 + uv(1) * e2 + s.value(2) * n0;
      h.normal = (n0 - s.du(2) * e1 - s.dv(2) * e2).normalized();
    } else {
      h.point = s.value;
      const Eigen::Vector3d n = s.du.cross(s.dv);
      h.normal = n.norm() > 1e-12 ? n.normalized() : n0;
    }
    h.parent = result.points.empty() ? -1 : static_cast<std::int64_t>(result.points.size()) - 1;
    return h;
  }
};

SplinePlanner::SplinePlanner(const SplineOptions& options) : state_(std::make_unique<State>()) {
  validate(options);
  state_->o = options;
}

SplinePlanner::~SplinePlanner() = default;
SplinePlanner::SplinePlanner(SplinePlanner&&) noexcept = default;
SplinePlanner& SplinePlanner::operator=(SplinePlanner&&) noexcept = default;

Eigen::Vector4d SplinePlanner::domain() const { return state_->domain; }

void SplinePlanner::begin(const Hypothesis& first) {
  State& s = *state_;
  if (!s.o.workspace.contains(first.point))
    throw ParameterError("start", "the start point lies outside the workspace box (reach)");
  s.origin = first.point;
  s.n0 = first.normal.normalized();
  const TangentFrame f = tangentFrame(s.n0);
  s.e1 = f.x, s.e2 = f.y;
  const Eigen::Vector4d fp = s.footprint();
  s.domain = s.o.domain ? *s.o.domain : fp;
  s.checkDomain(fp);
  s.nu = static_cast<std::size_t>(std::floor((s.domain(2) - s.domain(0)) / s.o.step + 1e-9)) + 1;
  s.nv = static_cast<std::size_t>(std::floor((s.domain(3) - s.domain(1)) / s.o.step + 1e-9)) + 1;
  s.makeOrder();
  s.makeFit();
  // The start reading pins the thin-plate null space: its point, and its tangent plane as the slope
  // (height form) or as the parameter directions (parametric form, u and v in mm along e1 and e2).
  s.fit->addValue(0.0, 0.0, s.o.form == SplineForm::Height ? Eigen::Vector3d::Zero() : s.origin);
  const double w = s.o.step * s.o.step;
  if (s.o.form == SplineForm::Height)
    s.fit->addDerivatives(0.0, 0.0, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), w);
  else
    s.fit->addDerivatives(0.0, 0.0, s.e1, s.e2, w);
  s.refit();
  s.result.hypotheses = 0;
  s.begun = true;
}

std::optional<Hypothesis> SplinePlanner::next() {
  State& s = *state_;
  if (!s.begun) throw std::logic_error("SplinePlanner: next() before begin()");
  if (s.o.probeBudget != 0 && s.result.probeCount() >= s.o.probeBudget) {
    s.result.budgetExhausted = !s.aside.empty() || s.cursor < s.nu * s.nv;
    return std::nullopt;
  }
  if (!s.aside.empty()) {
    Pending p = s.aside.front();
    s.aside.pop_front();
    s.pending.push_back(p);
    return p.h;
  }
  while (s.cursor < s.nu * s.nv) {
    const std::size_t k = s.cursor++;
    if (s.rowStarts[k] && s.sinceFit > 0) s.refit();  // a row starts
    const Eigen::Vector2d uv = s.node(k);
    const Hypothesis h = s.predict(uv);
    if (!s.o.workspace.contains(h.point)) {
      ++s.result.outsideWorkspace;
      continue;
    }
    ++s.result.hypotheses;
    s.pending.push_back({h, uv});
    return h;
  }
  return std::nullopt;
}

void SplinePlanner::putBack(const std::vector<Hypothesis>& aside) {
  State& s = *state_;
  for (auto it = aside.rbegin(); it != aside.rend(); ++it) {
    const auto p = std::find_if(s.pending.begin(), s.pending.end(),
                                [&](const Pending& q) { return q.h.point == it->point; });
    if (p == s.pending.end())
      throw std::logic_error("SplinePlanner: putBack() of a target not taken with next()");
    s.aside.push_front(*p);
    s.pending.erase(p);
  }
}

void SplinePlanner::report(const Hypothesis& h, const SensorPose& pose,
                           const std::optional<Measurement>& reading) {
  State& s = *state_;
  const auto p = std::find_if(s.pending.begin(), s.pending.end(),
                              [&](const Pending& q) { return q.h.point == h.point; });
  if (p == s.pending.end())
    throw std::logic_error("SplinePlanner: report() of a target not taken with next()");
  const Eigen::Vector2d uv = p->uv;
  s.pending.erase(p);
  const bool surface = reading && s.o.workspace.contains(reading->point);
  s.result.addProbe({h.point, pose, surface ? ProbeOutcome::Surface : ProbeOutcome::Boundary,
                     surface ? reading->point : Eigen::Vector3d::Zero()},
                    h.parent);
  if (!surface) {
    ++s.result.boundaryProbes;
    return;
  }
  const Eigen::Vector3d& q = reading->point;
  const Eigen::Vector3d& n = reading->normal;
  s.result.points.push_back(q);
  s.result.normals.push_back(n);
  s.result.stepCurvature.push_back(
      h.parent >= 0 ? chordNormalCurvature(s.result.points[h.parent], s.result.normals[h.parent], q, n)
                    : std::numeric_limits<double>::quiet_NaN());
  s.addToFit(q, n, uv);
  if (s.sinceFit >= s.o.refitEvery) s.refit();
}

std::size_t SplinePlanner::openTargets() const {
  const State& s = *state_;
  return s.aside.size() + (s.nu * s.nv - s.cursor);
}

const ScanResult& SplinePlanner::result() const { return state_->result; }
void SplinePlanner::streamProbes(const ProbeStreamOptions& o) { state_->result.probeList.stream(o); }

ScanResult SplinePlanner::takeResult() {
  State& s = *state_;
  if (s.o.probeBudget != 0 && s.result.probeCount() >= s.o.probeBudget && openTargets() > 0)
    s.result.budgetExhausted = true;
  return std::move(s.result);
}

}  // namespace csfa
