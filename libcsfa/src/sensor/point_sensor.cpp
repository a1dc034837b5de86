#include "csfa/sensor/point_sensor.h"

#include "csfa/sensor/plane_fit_sensor.h"
#include "sensor/internal/beam_rig.h"

namespace csfa {

struct PointSensor::Impl {
  internal::BeamRig rig;
  BeamPattern positions = triLaserPattern();
};

PointSensor::PointSensor(const RayCaster& caster, const BeamModelOptions& options)
    : impl_(std::make_unique<Impl>(Impl{internal::BeamRig(caster, options, 1)})) {}

PointSensor::~PointSensor() = default;

double PointSensor::standoff() const { return impl_->rig.options().standoff; }

std::string PointSensor::saveState() const {
  internal::StateWriter w;
  w.tag("point");
  impl_->rig.save(w);
  return w.str();
}

void PointSensor::restoreState(const std::string& state) {
  internal::StateReader r(state);
  r.tag("point");
  impl_->rig.restore(r);
  r.finish();
}

std::optional<Measurement> PointSensor::measure(const SensorPose& pose) {
  const Eigen::Vector3d axis = pose.axis.normalized();
  const TangentFrame f = tangentFrame(axis);
  const double r = impl_->rig.options().beamRadius;
  std::vector<internal::BeamShot> shots;
  visited_.clear();
  for (const Eigen::Vector2d& ab : impl_->positions) {
    const Eigen::Vector3d origin = pose.origin + r * (ab.x() * f.x + ab.y() * f.y);
    shots.push_back({origin, 0});  // one laser at every position
    visited_.push_back(SensorPose{origin, axis});
  }
  const auto points = impl_->rig.read(shots, axis, f);
  if (!points) return std::nullopt;
  const Eigen::Vector3d p[3] = {(*points)[0], (*points)[1], (*points)[2]};
  const auto plane = internal::planeThroughThree(p, pose.origin, axis);
  if (!plane) return std::nullopt;
  return Measurement{plane->point, plane->normal};
}

}  // namespace csfa
