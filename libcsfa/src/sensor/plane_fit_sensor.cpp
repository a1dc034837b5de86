#include "csfa/sensor/plane_fit_sensor.h"

#include <cmath>
#include <numbers>
#include <string>

#include "csfa/error.h"
#include "sensor/internal/beam_rig.h"

namespace csfa {

BeamPattern triLaserPattern() {
  BeamPattern out;
  for (int k = 0; k < 3; ++k) {
    const double t = 2.0 * std::numbers::pi * k / 3.0;  // TriLaser's expression, so the same bits
    out.emplace_back(std::cos(t), std::sin(t));
  }
  return out;
}

BeamPattern gridPattern(int n) {
  if (n < 2 || n > 100)
    throw ParameterError("--sensor array:N needs N in [2, 100], got " + std::to_string(n));
  BeamPattern out;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) out.emplace_back(-1.0 + 2.0 * i / (n - 1), -1.0 + 2.0 * j / (n - 1));
  return out;
}

struct PlaneFitSensor::Impl {
  internal::BeamRig rig;
  BeamPattern pattern;
};

namespace {
int checkedBeams(const BeamPattern& pattern) {
  if (pattern.size() < 3) throw ParameterError("a plane-fit sensor needs at least 3 beams");
  return static_cast<int>(pattern.size());
}
}  // namespace

PlaneFitSensor::PlaneFitSensor(const RayCaster& caster, const BeamModelOptions& options, BeamPattern pattern)
    : impl_(std::make_unique<Impl>(
          Impl{internal::BeamRig(caster, options, checkedBeams(pattern)), std::move(pattern)})),
      lastResidual_(std::numeric_limits<double>::quiet_NaN()) {}

PlaneFitSensor::~PlaneFitSensor() = default;

double PlaneFitSensor::standoff() const { return impl_->rig.options().standoff; }

std::string PlaneFitSensor::saveState() const {
  internal::StateWriter w;
  w.tag("plane-fit");
  w.u64(impl_->pattern.size());
  impl_->rig.save(w);
  return w.str();
}

void PlaneFitSensor::restoreState(const std::string& state) {
  internal::StateReader r(state);
  r.tag("plane-fit");
  if (r.u64() != impl_->pattern.size()) throw InputError("sensor state: saved by a sensor with other beams");
  impl_->rig.restore(r);
  r.finish();
}

std::optional<Measurement> PlaneFitSensor::measure(const SensorPose& pose) {
  lastResidual_ = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d axis = pose.axis.normalized();
  TangentFrame f = tangentFrame(axis);
  if (pose.roll != 0.0) {  // the tool frame turned about the axis: the pattern and the misalignments
    const double c = std::cos(pose.roll), s = std::sin(pose.roll);
    f = TangentFrame{c * f.x + s * f.y, c * f.y - s * f.x};
  }
  const double r = impl_->rig.options().beamRadius;
  std::vector<internal::BeamShot> shots;
  shots.reserve(impl_->pattern.size());
  for (std::size_t k = 0; k < impl_->pattern.size(); ++k) {
    const Eigen::Vector2d& ab = impl_->pattern[k];
    const Eigen::Vector3d offset = r * (ab.x() * f.x + ab.y() * f.y);  // beamOffsets()' expression
    shots.push_back({pose.origin + offset, static_cast<int>(k)});
  }
  const auto points = impl_->rig.read(shots, axis, f);
  if (!points) return std::nullopt;
  if (points->size() == 3) {
    const Eigen::Vector3d p[3] = {(*points)[0], (*points)[1], (*points)[2]};
    const auto plane = internal::planeThroughThree(p, pose.origin, axis);
    if (!plane) return std::nullopt;
    return Measurement{plane->point, plane->normal};
  }
  const auto fit = internal::leastSquaresPlane(*points, pose.origin, axis);
  if (!fit) return std::nullopt;
  lastResidual_ = fit->rms;
  return Measurement{fit->plane.point, fit->plane.normal};
}

}  // namespace csfa
