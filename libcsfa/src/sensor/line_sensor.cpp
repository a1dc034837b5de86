#include "csfa/sensor/line_sensor.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>

#include "csfa/error.h"
#include "sensor/internal/beam_rig.h"

namespace csfa {

void validate(const LineSensorOptions& o) {
  if (!(o.beams >= 2 && o.beams <= 10000))
    throw ParameterError("--sensor line:N needs N in [2, 10000], got " + std::to_string(o.beams));
  if (!(o.parentRadius >= 0.0 && std::isfinite(o.parentRadius)))
    throw ParameterError("line sensor parent radius must be >= 0 mm, got " + std::to_string(o.parentRadius));
}

namespace {

// One measured line, kept so that a later reading one step away can use it as its parent.
struct StoredLine {
  Eigen::Vector3d origin, axis, u;  // tool pose and line direction (unit, perpendicular to axis)
  Eigen::Vector3d point, normal;    // the reading it gave
  internal::ProfileFit profile;     // range h(t) along the axis, t along u from origin (degree 2 if N > 2)
};

// A line read at one pose: the straight-line fit at the axis and the profile to store.
struct LineRead {
  double height = 0.0, slope = 0.0;  // h(0) and h'(0) of the straight-line fit: range and d range / dt
  internal::ProfileFit profile;
  double residual = 0.0;  // RMS about the stored profile, mm (NaN without redundancy)
};

std::int64_t cellKey(const Eigen::Vector3d& p, double cell) {
  const auto c = (p / cell).array().floor().cast<std::int64_t>();
  return (c.x() * 73856093) ^ (c.y() * 19349663) ^ (c.z() * 83492791);
}

}  // namespace

struct LineSensor::Impl {
  internal::BeamRig rig;
  double parentRadius;
  bool alwaysCross;
  std::vector<double> unit;  // beam positions along the line, in units of the beam radius
  std::vector<StoredLine> lines;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> grid;  // cell of `parentRadius` -> lines

  std::optional<LineRead> read(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis,
                               const TangentFrame& f, const Eigen::Vector3d& u);
  const StoredLine* findParent(const Eigen::Vector3d& target, const Eigen::Vector3d& axis) const;
  void store(StoredLine line);
};

std::optional<LineRead> LineSensor::Impl::read(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis,
                                               const TangentFrame& f, const Eigen::Vector3d& u) {
  const double r = rig.options().beamRadius;
  std::vector<internal::BeamShot> shots;
  for (std::size_t k = 0; k < unit.size(); ++k)
    shots.push_back({origin + (r * unit[k]) * u, static_cast<int>(k)});
  const auto points = rig.read(shots, axis, f);
  if (!points) return std::nullopt;
  std::vector<double> t, h;
  for (const auto& p : *points) {
    t.push_back((p - origin).dot(u));
    h.push_back((p - origin).dot(axis));
  }
  LineRead out;
  const internal::ProfileFit line = internal::fitProfile(t, h, 1);
  out.height = line.c0;
  out.slope = line.c1;
  out.profile = unit.size() > 2 ? internal::fitProfile(t, h, 2) : line;
  out.residual = out.profile.rms;
  return out;
}

const StoredLine* LineSensor::Impl::findParent(const Eigen::Vector3d& target,
                                               const Eigen::Vector3d& axis) const {
  const StoredLine* best = nullptr;
  double bestDot = -2.0, bestDist = 0.0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const auto it = grid.find(cellKey(target + parentRadius * Eigen::Vector3d(dx, dy, dz), parentRadius));
        if (it == grid.end()) continue;
        for (const std::size_t i : it->second) {
          const StoredLine& s = lines[i];
          const double dist = (s.point - target).norm();
          if (dist > parentRadius) continue;
          const double dot = -s.normal.dot(axis);
          if (dot > bestDot || (dot == bestDot && dist < bestDist)) {
            best = &s;
            bestDot = dot;
            bestDist = dist;
          }
        }
      }
  return best;
}

void LineSensor::Impl::store(StoredLine line) {
  const std::int64_t key = cellKey(line.point, parentRadius);
  auto& cell = grid[key];
  // Hash collisions put distant lines in one bucket; findParent() checks the distance, so the bucket
  // only needs to hold every line of the cell.
  cell.push_back(lines.size());
  lines.push_back(std::move(line));
}

LineSensor::LineSensor(const RayCaster& caster, const BeamModelOptions& beams, const LineSensorOptions& line)
    : impl_([&] {
        validate(line);
        auto impl =
            std::make_unique<Impl>(Impl{internal::BeamRig(caster, beams, line.beams),
                                        line.parentRadius > 0.0 ? line.parentRadius : 2.0 * beams.beamRadius,
                                        line.alwaysCross,
                                        {},
                                        {},
                                        {}});
        for (int k = 0; k < line.beams; ++k) impl->unit.push_back(-1.0 + 2.0 * k / (line.beams - 1));
        return impl;
      }()),
      lastResidual_(std::numeric_limits<double>::quiet_NaN()) {}

LineSensor::~LineSensor() = default;

double LineSensor::standoff() const { return impl_->rig.options().standoff; }

namespace {
void putVector(internal::StateWriter& w, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) w.f64(v(k));
}
Eigen::Vector3d getVector(internal::StateReader& r) {
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v(k) = r.f64();
  return v;
}
}  // namespace

std::string LineSensor::saveState() const {
  internal::StateWriter w;
  w.tag("line");
  w.u64(impl_->unit.size());
  impl_->rig.save(w);
  w.u64(crossed_);
  w.u64(impl_->lines.size());
  for (const StoredLine& s : impl_->lines) {
    for (const Eigen::Vector3d* v : {&s.origin, &s.axis, &s.u, &s.point, &s.normal}) putVector(w, *v);
    for (const double c : {s.profile.c0, s.profile.c1, s.profile.c2, s.profile.rms}) w.f64(c);
  }
  return w.str();
}

void LineSensor::restoreState(const std::string& state) {
  internal::StateReader r(state);
  r.tag("line");
  if (r.u64() != impl_->unit.size())
    throw InputError("sensor state: saved by a line sensor with other beams");
  impl_->rig.restore(r);
  crossed_ = r.u64();
  const std::uint64_t n = r.u64();
  impl_->lines.clear();
  impl_->grid.clear();
  for (std::uint64_t i = 0; i < n; ++i) {
    StoredLine s;
    for (Eigen::Vector3d* v : {&s.origin, &s.axis, &s.u, &s.point, &s.normal}) *v = getVector(r);
    for (double* c : {&s.profile.c0, &s.profile.c1, &s.profile.c2, &s.profile.rms}) *c = r.f64();
    impl_->store(std::move(s));  // the grid as the readings built it: same lines in the same order
  }
  r.finish();
}

std::optional<Measurement> LineSensor::measure(const SensorPose& pose) {
  visited_.clear();
  lastResidual_ = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d axis = pose.axis.normalized();
  const TangentFrame f = tangentFrame(axis);
  const StoredLine* parent =
      impl_->alwaysCross ? nullptr
                         : impl_->findParent(pose.origin + impl_->rig.options().standoff * axis, axis);
  Eigen::Vector3d u = f.x;
  if (parent) {
    const Eigen::Vector3d across = axis.cross(parent->u);
    if (across.norm() > 0.5)
      u = across.normalized();  // else the parent's line is too steep to cross
    else
      parent = nullptr;
  }
  const auto first = impl_->read(pose.origin, axis, f, u);
  if (!first) return std::nullopt;
  lastResidual_ = first->residual;
  const Eigen::Vector3d tangent = u + first->slope * axis;
  Eigen::Vector3d point = pose.origin + first->height * axis;
  Eigen::Vector3d other;
  if (parent) {
    // The parent's tangent where its line passes nearest the new point (parent profile, quadratic).
    const internal::ProfileFit& q = parent->profile;
    const double t = (point - parent->origin).dot(parent->u);
    other = parent->u + (q.c1 + 2.0 * q.c2 * t) * parent->axis;
  } else {
    // No parent: a second line at the same pose, turned by 90 degrees about the axis.
    const Eigen::Vector3d v = axis.cross(u);
    visited_ = {pose, pose};
    ++crossed_;
    const auto second = impl_->read(pose.origin, axis, f, v);
    if (!second) return std::nullopt;
    if (std::isnan(lastResidual_) || second->residual > lastResidual_) lastResidual_ = second->residual;
    other = v + second->slope * axis;
    point = pose.origin + 0.5 * (first->height + second->height) * axis;
  }
  Eigen::Vector3d n = tangent.cross(other);
  const double len = n.norm();
  if (!(len > 1e-9)) return std::nullopt;
  n /= len;
  if (n.dot(axis) > 0.0) n = -n;
  if (!impl_->alwaysCross) impl_->store(StoredLine{pose.origin, axis, u, point, n, first->profile});
  return Measurement{point, n};
}

}  // namespace csfa
