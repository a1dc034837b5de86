#include "csfa/sensor/robust_sensor.h"

#include <cmath>
#include <numbers>
#include <string>

#include "csfa/error.h"
#include "sensor/internal/sensor_state.h"

namespace csfa {

void validate(const RobustOptions& o) {
  if (!(o.maxNormalDeviationDeg > 0.0 && o.maxNormalDeviationDeg <= 90.0))
    throw ParameterError("robust measurement: maximum normal deviation must be in (0, 90] degrees, got " +
                         std::to_string(o.maxNormalDeviationDeg));
  if (!(o.maxResidual > 0.0))
    throw ParameterError("robust measurement: maximum beam residual must be > 0 mm, got " +
                         std::to_string(o.maxResidual));
}

RobustSensor::RobustSensor(std::unique_ptr<Sensor> inner, const RobustOptions& options)
    : inner_(std::move(inner)), options_(options) {
  if (!inner_) throw ParameterError("robust measurement needs a sensor to wrap");
  validate(options_);
}

std::string RobustSensor::saveState() const {
  internal::StateWriter w;
  w.tag("robust");
  w.u64(rejected_);
  w.u64(remeasured_);
  w.u64(noDataRereads_);
  w.bytes(inner_->saveState());
  return w.str();
}

void RobustSensor::restoreState(const std::string& state) {
  internal::StateReader r(state);
  r.tag("robust");
  rejected_ = r.u64();
  remeasured_ = r.u64();
  noDataRereads_ = r.u64();
  const std::string inner = r.bytes();
  r.finish();
  inner_->restoreState(inner);
}

bool RobustSensor::consistent(const SensorPose& pose, const Measurement& m) const {
  const double cosMax = std::cos(options_.maxNormalDeviationDeg * std::numbers::pi / 180.0);
  if (!(-m.normal.dot(pose.axis.normalized()) >= cosMax)) return false;
  const double residual = inner_->lastResidual();
  return std::isnan(residual) || residual <= options_.maxResidual;
}

std::optional<Measurement> RobustSensor::measure(const SensorPose& pose) {
  visited_.clear();
  auto appendVisited = [&] {
    const auto v = inner_->lastVisitedPoses();
    if (v.empty())
      visited_.push_back(pose);
    else
      visited_.insert(visited_.end(), v.begin(), v.end());
  };
  auto first = inner_->measure(pose);
  const bool firstOk = first && consistent(pose, *first);
  if (firstOk || (!first && !options_.remeasureNoData)) {
    visited_ = inner_->lastVisitedPoses();  // one reading: report exactly what the inner sensor did
    return first;
  }
  appendVisited();
  ++remeasured_;
  if (!first) ++noDataRereads_;
  auto second = inner_->measure(pose);
  appendVisited();
  if (second && consistent(pose, *second)) return second;
  if (first || second) ++rejected_;
  return std::nullopt;
}

}  // namespace csfa
