#pragma once
// The sensor seam: the planner asks for a pose and receives a measurement or "no data". It never knows
// whether the sensor is simulated, a replayed log or real hardware.
#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "csfa/error.h"

namespace csfa {

// Tool (sensor) pose in world, mm. The tool z axis is `axis`: the beams travel along it.
struct SensorPose {
  Eigen::Vector3d origin;  // tool centre point (the sensor face), mm
  Eigen::Vector3d axis;    // unit beam direction (= -surface normal when placed on a surface)
  double roll = 0.0;       // turn of the beam pattern about `axis`, radians, right-handed (from x
                           // towards y of tangentFrame(axis), geometry/tangent_frame.h); default 0:
                           // the pattern as that frame places it. The tri-laser and the plane-fit
                           // sensors (sensor_model.h) read it; the point and line sensors ignore it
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

  // A hint: the sensor may soon be asked to measure at these poses (the targets the planner has just
  // put on its open list; some are dropped unmeasured). A sensor may prepare for them, or ignore the
  // hint (default); what measure() returns must not depend on it. The simulated tri-laser casts their
  // beams ahead as ray packets and keeps the hits until the pose is measured (tri_laser.h).
  virtual void prefetch(std::span<const SensorPose> poses) { (void)poses; }
  // Whether prefetch() does anything: the scan loop computes the hinted poses only when it does.
  virtual bool usesPrefetch() const { return false; }

  // The optional rest of the interface has defaults that describe a sensor reading once, from the
  // requested pose, with nothing to report. The scan loop queries it after every measure().

  // Sensor positions occupied by the last measure(), in visiting order, one entry per reading taken
  // (a position repeated when the sensor read again without moving). Empty (default): exactly one
  // reading, at the requested pose. The point sensor returns its three positions around the target
  // (six when re-measured). The scan loop counts every entry as one probe move, runs the path (and
  // the robot) from the previous position through the entries in turn, and starts the next move from
  // the last entry.
  virtual std::vector<SensorPose> lastVisitedPoses() const { return {}; }
  // RMS distance of the last reading's beam points from the fitted surface, mm; NaN (default) when
  // the fit has no redundancy (three beams) or there was no reading.
  virtual double lastResidual() const { return std::numeric_limits<double>::quiet_NaN(); }
  // Readings discarded as inconsistent since construction (robust measurement, robust_sensor.h).
  virtual std::size_t rejectedReadings() const { return 0; }
  // Readings repeated once because the first was inconsistent or empty, since construction.
  virtual std::size_t remeasuredReadings() const { return 0; }

  // Checkpoint and resume (scan/checkpoint.h): everything readings change inside the sensor (random
  // streams, remembered lines, counters) as bytes. restoreState() on a sensor built with the same
  // options puts it where saveState() was taken, so it reads next exactly what the saved one would
  // have read. Default: a sensor without state (empty bytes; restoring anything else throws).
  virtual std::string saveState() const { return {}; }
  // Throws InputError("sensor state: ...") when the bytes are not a state of this kind of sensor.
  virtual void restoreState(const std::string& state) {
    if (!state.empty())
      throw InputError("sensor state: this sensor keeps no state, but the saved one has some");
  }
};

}  // namespace csfa
