#pragma once
// A single laser distance sensor. One reading gives one range, so a surface point with a normal takes
// three: the robot puts the laser at three positions around the target, on the circle of radius
// `beamRadius` about the requested tool axis at 0, 120 and 240 degrees (the tri-laser's beam feet),
// keeping the axis direction, and the reading is the plane through the three beam points, crossed
// with the requested axis. Geometry, window, noise and accuracy are therefore the tri-laser's
// (plane_fit_sensor.h), but the one laser carries one misalignment at all three positions and a
// reading costs three moves: lastVisitedPoses() returns the three positions.
#include <memory>
#include <optional>
#include <vector>

#include "csfa/raycast/ray_caster.h"
#include "csfa/sensor/beam_model.h"
#include "csfa/sensor/sensor.h"

namespace csfa {

class PointSensor final : public Sensor {
 public:
  // `caster` must outlive the sensor. Throws ParameterError on bad options.
  PointSensor(const RayCaster& caster, const BeamModelOptions& options);
  ~PointSensor() override;
  std::optional<Measurement> measure(const SensorPose& pose) override;
  double standoff() const override;
  // The three laser positions of the last measure(), whether or not it returned data (a real
  // controller could stop at the first position that sees nothing; this model always visits all
  // three, so boundary probes are counted at their full cost).
  std::vector<SensorPose> lastVisitedPoses() const override { return visited_; }
  // The random streams (beam_model.h).
  std::string saveState() const override;
  void restoreState(const std::string& state) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<SensorPose> visited_;
};

}  // namespace csfa
