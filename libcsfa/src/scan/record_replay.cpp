#include "csfa/scan/record_replay.h"

#include <string>
#include <utility>

#include "csfa/error.h"
#include "csfa/io/parse.h"

namespace csfa {

std::optional<Measurement> RecordingSensor::measure(const SensorPose& pose) {
  std::optional<Measurement> m = inner_.measure(pose);
  log_.push_back({pose, m, inner_.lastVisitedPoses()});
  return m;
}

ReplaySensor::ReplaySensor(std::vector<ReadingRecord> log, const ReplayOptions& options)
    : log_(std::move(log)), options_(options) {
  if (!(options.standoff > 0.0)) throw ParameterError("standoff", "must be > 0 mm");
  if (!(options.originTolerance > 0.0) || !(options.axisTolerance > 0.0))
    throw ParameterError("tolerance", "must be > 0");
}

std::optional<Measurement> ReplaySensor::measure(const SensorPose& pose) {
  const std::size_t k = next_;
  const auto describe = [](const SensorPose& p) {
    return "origin " + formatNumbers(p.origin.data(), 3) + " direction " + formatNumbers(p.axis.data(), 3);
  };
  if (k >= log_.size())
    throw InputError("probe " + std::to_string(k) + ": the log ends after " + std::to_string(log_.size()) +
                     " readings; the planner asks for " + describe(pose));
  const ReadingRecord& r = log_[k];
  if ((r.pose.origin - pose.origin).norm() > options_.originTolerance ||
      (r.pose.axis - pose.axis).norm() > options_.axisTolerance)
    throw InputError("probe " + std::to_string(k) + ": the log holds no reading for " + describe(pose) +
                     " (it holds " + describe(r.pose) + "; was it recorded with other options?)");
  ++next_;
  return r.reading;
}

}  // namespace csfa
