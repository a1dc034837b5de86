#pragma once
// The sensor seam: the planner asks for a pose and receives a measurement or "no data". It never knows
// whether the sensor is simulated, a replayed log or real hardware.
#include <optional>

#include <Eigen/Core>

namespace csfa {

// Tool (sensor) pose in world, mm. The tool z axis is `axis`: the beams travel along it.
struct SensorPose {
  Eigen::Vector3d origin;  // tool centre point (the sensor face), mm
  Eigen::Vector3d axis;    // unit beam direction (= -surface normal when placed on a surface)
};

// A surface point and its normal as the sensor sees them.
struct Measurement {
  Eigen::Vector3d point;   // where the tool axis crosses the measured plane, mm
  Eigen::Vector3d normal;  // unit, oriented towards the sensor (n . axis < 0)
};

class Sensor {
 public:
  virtual ~Sensor() = default;
  // One reading at `pose`; nothing when any beam misses or reads out of range (ambient space).
  virtual std::optional<Measurement> measure(const SensorPose& pose) = 0;
  // Nominal distance from the tool centre point to the surface along the axis, mm.
  virtual double standoff() const = 0;
};

}  // namespace csfa
