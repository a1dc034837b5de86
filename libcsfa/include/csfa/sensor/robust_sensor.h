#pragma once
// Robust measurement: what a real scanning system does with a reading it does not trust. Wraps any
// sensor and checks every reading against two expectations:
//  * neighbours: the planner puts the sensor along the parent's normal (pose.axis = -parent normal),
//    and on a smooth surface the normal one step d away differs from it by about d * kappa (1.2 degrees
//    at d = 3 mm on a 150 mm sphere). A reading whose normal is more than `maxNormalDeviationDeg`
//    from -pose.axis disagrees with its parent;
//  * beams: a sensor with redundant beams (lastResidual() is a number, four or more beams) whose beam
//    points lie farther than `maxResidual` (RMS) from the fitted surface has an inconsistent beam.
// A reading that fails a check, or returns no data when `remeasureNoData` is set, is taken once more
// at the same pose (new noise, new dropout and outlier draws; misalignment stays). If the second
// reading has data and passes it is returned; otherwise the probe yields "no data" to the planner.
// Counters (since construction):
//  * remeasuredReadings(): probes that took a second reading, for either reason;
//  * noDataRereads(): of those, the ones whose first reading had no data (a true boundary always
//    costs two readings with `remeasureNoData`);
//  * rejectedReadings(): probes discarded because a reading with data failed a check (the planner
//    saw "no data" although the sensor saw the surface).
//
// With three beams only the neighbour check applies: an outlier in one beam tilts the plane, so it is
// caught when its range error exceeds about 1.5 r tan(maxNormalDeviationDeg).
// Deterministic: the wrapper draws nothing itself; same inner sensor and poses give the same output.
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "csfa/sensor/sensor.h"

namespace csfa {

struct RobustOptions {
  double maxNormalDeviationDeg = 10.0;  // largest accepted angle between the measured normal and
                                        // -pose.axis, degrees; default 10 (d kappa of the test pieces
                                        // at their steps is <= 3.5; the factory's 0 widens it with
                                        // the noise, sensor_model.h); (0, 90]
  double maxResidual = 0.25;            // largest accepted RMS beam residual, mm; default 0.25
                                        // (5 sigma at 0.05 mm noise; the factory's 0 means
                                        // 0.1 + 4 sigma); > 0
  bool remeasureNoData = true;          // also re-read once when the first reading has no data (a
                                        // dropout looks like an edge); default true
};
void validate(const RobustOptions& options);  // throws ParameterError naming the field

class RobustSensor final : public Sensor {
 public:
  explicit RobustSensor(std::unique_ptr<Sensor> inner, const RobustOptions& options = {});
  std::optional<Measurement> measure(const SensorPose& pose) override;
  double standoff() const override { return inner_->standoff(); }
  // Every position the inner sensor occupied over both readings, in order (the pose repeated for a
  // sensor that reads from the requested pose); empty when the first reading was accepted and the
  // inner sensor reported nothing.
  std::vector<SensorPose> lastVisitedPoses() const override { return visited_; }
  double lastResidual() const override { return inner_->lastResidual(); }
  std::size_t rejectedReadings() const override { return rejected_ + inner_->rejectedReadings(); }
  std::size_t remeasuredReadings() const override { return remeasured_ + inner_->remeasuredReadings(); }
  // Second readings taken because the first had no data (a subset of remeasuredReadings()).
  std::size_t noDataRereads() const { return noDataRereads_; }
  // The counters and the inner sensor's state.
  std::string saveState() const override;
  void restoreState(const std::string& state) override;
  const Sensor& inner() const { return *inner_; }
  Sensor& inner() { return *inner_; }

 private:
  bool consistent(const SensorPose& pose, const Measurement& m) const;
  std::unique_ptr<Sensor> inner_;
  RobustOptions options_;
  std::vector<SensorPose> visited_;
  std::size_t rejected_ = 0, remeasured_ = 0, noDataRereads_ = 0;
};

}  // namespace csfa
