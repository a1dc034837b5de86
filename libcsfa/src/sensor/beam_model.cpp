#include "csfa/sensor/beam_model.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "csfa/error.h"
#include "sensor/internal/beam_rig.h"

namespace csfa {

namespace {
std::string num(double v) { return formatNumber(v); }
}  // namespace

void validate(const SensorFaults& f) {
  if (!(f.misalignDeg >= 0.0 && f.misalignDeg < 90.0))
    throw ParameterError("misalign", "must be in [0, 90) degrees, got " + num(f.misalignDeg));
  if (!(f.dropout >= 0.0 && f.dropout <= 1.0))
    throw ParameterError("dropout", "must be a probability in [0, 1], got " + num(f.dropout));
  if (!(f.outliers >= 0.0 && f.outliers <= 1.0))
    throw ParameterError("outliers", "must be a probability in [0, 1], got " + num(f.outliers));
  if (!(f.maxIncidenceDeg > 0.0 && f.maxIncidenceDeg <= 90.0))
    throw ParameterError("max_incidence",
                         "must be in (0, 90] degrees (90 = off), got " + num(f.maxIncidenceDeg));
}

void validate(const BeamModelOptions& o) {
  if (!(o.beamRadius > 0.0 && o.beamRadius <= 100.0))
    throw ParameterError("beam_radius", "must be in (0, 100] mm, got " + num(o.beamRadius));
  if (!(o.standoff > 0.0 && std::isfinite(o.standoff)))
    throw ParameterError("sensor stand-off must be a positive number of mm, got " + num(o.standoff));
  if (!(o.minRange >= 0.0 && o.minRange <= o.standoff))
    throw ParameterError("sensor minimum range must be in [0, stand-off] mm, got " + num(o.minRange));
  if (!(o.maxRange >= o.standoff && std::isfinite(o.maxRange)))
    throw ParameterError("sensor maximum range must be >= stand-off mm, got " + num(o.maxRange));
  if (!(o.noiseSigma >= 0.0 && o.noiseSigma <= 2.0))
    throw ParameterError("noise", "must be in [0, 2] mm, got " + num(o.noiseSigma));
  validate(o.faults);
}

namespace internal {

std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Stream indices of deriveSeed(); the noise stream is the seed itself (TriLaser's).
enum : std::uint64_t { kMisalignStream = 1, kDropoutStream = 2, kOutlierStream = 3 };

BeamRig::BeamRig(const RayCaster& caster, const BeamModelOptions& options, int lasers)
    : caster_(caster),
      options_(options),
      noise_(options.seed),
      dropout_(deriveSeed(options.seed, kDropoutStream)),
      outliers_(deriveSeed(options.seed, kOutlierStream)) {
  validate(options_);
  const double tilt = options_.faults.misalignDeg * std::numbers::pi / 180.0;
  cosTilt_ = std::cos(tilt);
  sinTilt_ = std::sin(tilt);
  cosMaxIncidence_ = std::cos(options_.faults.maxIncidenceDeg * std::numbers::pi / 180.0);
  UniformStream azimuth(deriveSeed(options.seed, kMisalignStream));
  for (int k = 0; k < lasers; ++k) {
    const double phi = 2.0 * std::numbers::pi * azimuth.next();
    tilt_.emplace_back(std::cos(phi), std::sin(phi));
  }
}

Eigen::Vector3d BeamRig::direction(int laser, const Eigen::Vector3d& axis, const TangentFrame& f) const {
  // Untilted beams keep the axis bit for bit (a 0 * x term could flip the sign of a zero component).
  if (options_.faults.misalignDeg == 0.0) return axis;
  const Eigen::Vector2d& t = tilt_[static_cast<std::size_t>(laser)];
  return (cosTilt_ * axis + sinTilt_ * (t.x() * f.x + t.y() * f.y)).normalized();
}

void BeamRig::cast(const std::vector<Ray>& rays, std::vector<std::optional<RayHit>>& hits) const {
  hits.assign(rays.size(), std::nullopt);
  if (rays.size() == 3) {  // the tri-laser's batched query, as TriLaser issues it
    const Ray r3[3] = {rays[0], rays[1], rays[2]};
    std::optional<RayHit> h3[3];
    caster_.intersect3(r3, h3);
    for (int k = 0; k < 3; ++k) hits[static_cast<std::size_t>(k)] = h3[k];
    return;
  }
  for (std::size_t k = 0; k < rays.size(); ++k) hits[k] = caster_.intersect(rays[k]);
}

// Faults of one beam whose ray hit; `range` holds the noisy range and may become an outlier. Draws
// from the dropout and outlier streams whenever those faults are on, whatever else happens.
bool BeamRig::beamReturns(const Ray& ray, const RayHit& hit, double& range) {
  const SensorFaults& f = options_.faults;
  bool returns = true;
  if (f.maxIncidenceDeg < 90.0 && -ray.direction.dot(hit.normal) < cosMaxIncidence_) returns = false;
  if (f.dropout > 0.0 && dropout_.next() < f.dropout) returns = false;
  if (f.outliers > 0.0 && outliers_.next() < f.outliers)
    range = options_.minRange + (options_.maxRange - options_.minRange) * outliers_.next();
  return returns && range >= options_.minRange && range <= options_.maxRange;
}

std::optional<std::vector<Eigen::Vector3d>> BeamRig::read(const std::vector<BeamShot>& shots,
                                                          const Eigen::Vector3d& axis,
                                                          const TangentFrame& frame) {
  std::vector<Ray> rays;
  rays.reserve(shots.size());
  for (const BeamShot& s : shots)
    rays.push_back(Ray{s.origin, direction(s.laser, axis, frame), options_.maxRange + 1.0});
  std::vector<std::optional<RayHit>> hits;
  cast(rays, hits);
  for (const auto& hit : hits)
    if (!hit) return std::nullopt;
  // One noise draw per beam of every reading whose beams all hit (TriLaser's stream), then the faults.
  std::vector<Eigen::Vector3d> points(shots.size());
  bool valid = true;
  for (std::size_t k = 0; k < shots.size(); ++k) {
    const double noise = options_.noiseSigma > 0.0 ? options_.noiseSigma * noise_.next() : 0.0;
    double range = hits[k]->distance + noise;
    valid = beamReturns(rays[k], *hits[k], range) && valid;
    points[k] = rays[k].origin + range * axis;
  }
  if (!valid) return std::nullopt;
  return points;
}

std::optional<AxisPlane> planeThroughThree(const Eigen::Vector3d (&p)[3], const Eigen::Vector3d& origin,
                                           const Eigen::Vector3d& axis) {
  Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]);
  const double len = n.norm();
  if (!(len > 0.0)) return std::nullopt;
  n /= len;
  if (n.dot(axis) > 0.0) n = -n;
  const double denom = n.dot(axis);
  if (std::abs(denom) < 1e-9) return std::nullopt;
  // Tool axis origin + s axis meets the plane n.(x - p0) = 0.
  const double s = n.dot(p[0] - origin) / denom;
  return AxisPlane{origin + s * axis, n};
}

std::optional<AxisPlaneFit> leastSquaresPlane(const std::vector<Eigen::Vector3d>& points,
                                              const Eigen::Vector3d& origin, const Eigen::Vector3d& axis) {
  if (points.size() < 3) return std::nullopt;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p;
  c /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return std::nullopt;
  // Eigenvalues ascending: the first eigenvector is the normal, the first eigenvalue the sum of squared
  // distances. A degenerate (collinear) beam set has two near-zero eigenvalues.
  if (!(eig.eigenvalues()(1) > 1e-12 * eig.eigenvalues()(2))) return std::nullopt;
  Eigen::Vector3d n = eig.eigenvectors().col(0).normalized();
  if (n.dot(axis) > 0.0) n = -n;
  const double denom = n.dot(axis);
  if (std::abs(denom) < 1e-9) return std::nullopt;
  const double s = n.dot(c - origin) / denom;
  const double rms = std::sqrt(std::max(eig.eigenvalues()(0), 0.0) / static_cast<double>(points.size()));
  return AxisPlaneFit{AxisPlane{origin + s * axis, n}, rms};
}

ProfileFit fitProfile(const std::vector<double>& t, const std::vector<double>& h, int degree) {
  const int m = degree + 1;
  const auto n = static_cast<Eigen::Index>(t.size());
  Eigen::MatrixXd a(n, m);
  Eigen::VectorXd b(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double tk = t[static_cast<std::size_t>(k)];
    a(k, 0) = 1.0;
    a(k, 1) = tk;
    if (m > 2) a(k, 2) = tk * tk;
    b(k) = h[static_cast<std::size_t>(k)];
  }
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(b);
  ProfileFit fit;
  fit.c0 = c(0);
  fit.c1 = c(1);
  fit.c2 = m > 2 ? c(2) : 0.0;
  fit.rms = n > m ? std::sqrt((a * c - b).squaredNorm() / static_cast<double>(n))
                  : std::numeric_limits<double>::quiet_NaN();
  return fit;
}

}  // namespace internal
}  // namespace csfa
