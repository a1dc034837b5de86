#pragma once
// Simulated tri-laser: three laser distance sensors (Panasonic HG-C1030 window: stand-off 30 mm, valid
// 25-35 mm, 10 um repeatability) parallel to the tool axis, 120 degrees apart on a circle of radius
// `beamRadius` about it. A reading is the plane through the three hits (Section 2 of the paper: "at
// least three distance measurements" give the normal).
#include <cstdint>
#include <memory>
#include <vector>

#include "csfa/raycast/ray_caster.h"
#include "csfa/sensor/sensor.h"

namespace csfa {
namespace internal {
class NormalStream;
}

struct TriLaserOptions {
  double beamRadius = 5.0;   // radius of the beam circle about the tool axis, mm; default 5; (0, 100]
  double standoff = 30.0;    // nominal range, mm; default 30; > 0
  double minRange = 25.0;    // shortest valid reading, mm; default 25; [0, standoff]
  double maxRange = 35.0;    // longest valid reading, mm; default 35; >= standoff
  double noiseSigma = 0.01;  // Gaussian range noise sigma, mm; default 0.01; [0, 1]
  std::uint64_t seed = 1;    // noise seed; same seed and poses give identical readings
  bool speculative = false;  // cast the beams of prefetch() hints ahead, as ray packets; the readings
                             // are identical either way (only the geometric hits are computed early).
                             // Off by default: in CSFA's depth-first fill about half the pushed
                             // targets are dropped unprobed, and a 12-ray packet costs more than half
                             // of four poses' single rays (bench/README.md, speculation_speedup)
};

// What the speculative casts did: poses whose beams prefetch() cast, how many of those measure() then
// used, and how many were overwritten unused by a later hint (the cache is direct-mapped). cast - used
// were wasted: targets the planner dropped before probing, or evicted.
struct SpeculationStats {
  std::size_t cast = 0, used = 0, evicted = 0;
};

// Throws ParameterError naming the field when an option is out of range.
void validate(const TriLaserOptions& options);

// Beam offsets from the tool centre in world, for a tool axis: r (cos t u + sin t v), t = 0, 120, 240
// degrees, with (u, v) the paper's Gram-Schmidt tangent frame of the axis. Exposed for tests.
std::array<Eigen::Vector3d, 3> beamOffsets(const Eigen::Vector3d& axis, double beamRadius);
// The same with the pattern turned by `roll` radians about the axis (SensorPose::roll): t = roll + 0,
// 120, 240 degrees. roll = 0 gives exactly the offsets above, bit for bit.
std::array<Eigen::Vector3d, 3> beamOffsets(const Eigen::Vector3d& axis, double beamRadius, double roll);

class TriLaser final : public Sensor {
 public:
  // `caster` must outlive the sensor.
  TriLaser(const RayCaster& caster, const TriLaserOptions& options);
  ~TriLaser() override;
  std::optional<Measurement> measure(const SensorPose& pose) override;
  // Casts the beams of `poses` now (in packets through RayCaster::intersectMany) and keeps the hits
  // until measure() is asked for that exact pose; the noise is still drawn in measure(). No-op when
  // options().speculative is false.
  void prefetch(std::span<const SensorPose> poses) override;
  bool usesPrefetch() const override { return options_.speculative; }
  const SpeculationStats& speculation() const { return stats_; }
  double standoff() const override { return options_.standoff; }
  const TriLaserOptions& options() const { return options_; }
  // The noise stream.
  std::string saveState() const override;
  void restoreState(const std::string& state) override;

 private:
  // The three beams at `pose` and the unit axis they travel along.
  void beams(const SensorPose& pose, Ray (&rays)[3], Eigen::Vector3d& axis) const;
  // Hits cast ahead for one pose; `pose` compared bit for bit.
  struct Ahead {
    SensorPose pose;
    double distance[3] = {0, 0, 0};
    std::uint8_t hit = 0;  // bit k: beam k hit
    bool full = false;     // holds an unused cast
  };
  static std::size_t slotOf(const SensorPose& pose);
  const RayCaster& caster_;
  TriLaserOptions options_;
  std::unique_ptr<internal::NormalStream> noise_;  // made ahead (sensor/internal/normal_stream.h)
  std::vector<Ahead> ahead_;  // direct-mapped on the pose, empty until the first prefetch()
  std::vector<Ray> aheadRays_;
  std::vector<std::optional<RayHit>> aheadHits_;
  SpeculationStats stats_;
};

}  // namespace csfa
