#pragma once
// Simulated tri-laser: three laser distance sensors (Panasonic HG-C1030 window: stand-off 30 mm, valid
// 25-35 mm, 10 um repeatability) parallel to the tool axis, 120 degrees apart on a circle of radius
// `beamRadius` about it. A reading is the plane through the three hits (Section 2 of the paper: "at
// least three distance measurements" give the normal).
#include <cstdint>
#include <random>

#include "csfa/raycast/ray_caster.h"
#include "csfa/sensor/sensor.h"

namespace csfa {

struct TriLaserOptions {
  double beamRadius = 5.0;   // radius of the beam circle about the tool axis, mm; default 5; (0, 100]
  double standoff = 30.0;    // nominal range, mm; default 30; > 0
  double minRange = 25.0;    // shortest valid reading, mm; default 25; [0, standoff]
  double maxRange = 35.0;    // longest valid reading, mm; default 35; >= standoff
  double noiseSigma = 0.01;  // Gaussian range noise sigma, mm; default 0.01; [0, 1]
  std::uint64_t seed = 1;    // noise seed; same seed and poses give identical readings
};

// Throws ParameterError naming the field when an option is out of range.
void validate(const TriLaserOptions& options);

// Beam offsets from the tool centre in world, for a tool axis: r (cos t u + sin t v), t = 0, 120, 240
// degrees, with (u, v) the paper's Gram-Schmidt tangent frame of the axis. Exposed for tests.
std::array<Eigen::Vector3d, 3> beamOffsets(const Eigen::Vector3d& axis, double beamRadius);

class TriLaser final : public Sensor {
 public:
  // `caster` must outlive the sensor.
  TriLaser(const RayCaster& caster, const TriLaserOptions& options);
  std::optional<Measurement> measure(const SensorPose& pose) override;
  double standoff() const override { return options_.standoff; }
  const TriLaserOptions& options() const { return options_; }
  // The noise stream.
  std::string saveState() const override;
  void restoreState(const std::string& state) override;

 private:
  double gaussian();
  const RayCaster& caster_;
  TriLaserOptions options_;
  std::mt19937_64 rng_;
  bool haveSpare_ = false;
  double spare_ = 0.0;
};

}  // namespace csfa
