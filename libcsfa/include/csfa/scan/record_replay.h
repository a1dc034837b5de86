#pragma once
// Record and replay at the sensor seam. A RecordingSensor wraps any sensor and logs every reading
// (pose asked for, and what came back); a ReplaySensor answers from such a log with no mesh and no
// hardware. Because the planner is deterministic, replaying a log with the options it was recorded
// with reproduces the scan exactly (points.ply and path.csv byte for byte); a planner that asks for a
// pose the log does not hold is told so, naming the probe.
#include <cstddef>
#include <optional>
#include <vector>

#include "csfa/sensor/sensor.h"
#include "csfa/sensor/tri_laser.h"

namespace csfa {

struct ReadingRecord {
  SensorPose pose;                     // where the sensor was (origin mm, unit beam direction)
  std::optional<Measurement> reading;  // what it read; nothing = no data
  std::vector<SensorPose> visited;     // Sensor::lastVisitedPoses() after the reading (empty: one
                                       // reading at `pose`); not in readings.csv, kept by checkpoints
};

class RecordingSensor : public Sensor {
 public:
  explicit RecordingSensor(Sensor& inner) : inner_(inner) {}
  std::optional<Measurement> measure(const SensorPose& pose) override;
  double standoff() const override { return inner_.standoff(); }
  std::vector<SensorPose> lastVisitedPoses() const override { return inner_.lastVisitedPoses(); }
  double lastResidual() const override { return inner_.lastResidual(); }
  std::size_t rejectedReadings() const override { return inner_.rejectedReadings(); }
  std::size_t remeasuredReadings() const override { return inner_.remeasuredReadings(); }
  std::string saveState() const override { return inner_.saveState(); }
  void restoreState(const std::string& state) override { inner_.restoreState(state); }
  const std::vector<ReadingRecord>& log() const { return log_; }

 private:
  Sensor& inner_;
  std::vector<ReadingRecord> log_;
};

struct ReplayOptions {
  double standoff = TriLaserOptions().standoff;  // the recorded sensor's stand-off, mm; default the
                                                 // tri-laser's (30); > 0
  double originTolerance = 1e-6;  // a pose matches the log when its origin is within this, mm; > 0
  double axisTolerance = 1e-9;    // ... and its unit direction within this; > 0
};

// Answers the k-th measure() with the k-th record, after checking that the pose asked for is the
// recorded one. Throws InputError "probe k: ..." when it is not, or when the log has ended.
class ReplaySensor : public Sensor {
 public:
  ReplaySensor(std::vector<ReadingRecord> log, const ReplayOptions& options = {});
  std::optional<Measurement> measure(const SensorPose& pose) override;
  double standoff() const override { return options_.standoff; }
  // The last answered record's visited poses.
  std::vector<SensorPose> lastVisitedPoses() const override {
    return next_ > 0 ? log_[next_ - 1].visited : std::vector<SensorPose>{};
  }
  std::size_t used() const { return next_; }  // records answered so far
  std::size_t size() const { return log_.size(); }

 private:
  std::vector<ReadingRecord> log_;
  ReplayOptions options_;
  std::size_t next_ = 0;
};

}  // namespace csfa
