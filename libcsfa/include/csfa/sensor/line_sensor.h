#pragma once
// A line profiler: N parallel beams on a segment of half-width `beamRadius` across the tool axis, read
// at once (beam k at origin + r (-1 + 2k / (N - 1)) u, u the line direction). One line holds one
// tangent of the surface, so the normal needs a second one: the line the sensor measured at the parent
// position, the reading whose normal the planner used to place the sensor (pose.axis = -parent normal).
//
// How a reading is formed (the sensor is stateful):
//  * Every reading stores its line: beam points, direction and the tool pose.
//  * The parent is the stored line whose measured normal is closest to -pose.axis among those whose
//    measured point lies within `parentRadius` of the target (pose.origin + standoff * axis); the
//    planner places the sensor along the parent's normal, so the parent matches it exactly.
//  * The robot turns the sensor about its axis so that the new line is perpendicular to the parent's
//    (u = axis x u_parent, normalised): the two lines cross and span the tangent plane.
//  * Profile fit h(t) = a + b t (least squares over the beams; t along u, h the range): the tangent
//    at the axis is u + b axis, and the point is origin + a axis.
//  * The parent's tangent is evaluated where the parent line passes nearest the new point, from a
//    least-squares quadratic of the parent profile (a line for N = 2).
//  * normal = new tangent x parent tangent, oriented towards the sensor.
//  * Without a parent (the first reading, a stored line too far away, or `alwaysCross`) the sensor
//    reads a second line at the same position turned by 90 degrees about the axis; lastVisitedPoses()
//    then reports the pose twice (two readings, no translation).
// Accuracy without noise: the point lies off the surface by the profile's mean sagitta,
// kappa r^2 (N + 1) / (6 (N - 1)). The normal is exact to first order when the step ran along the
// parent's line (the parent line passes through the new point) and with crossed lines. When the step s
// ran across the parent's line u, that line is a tangent at the parent, one step d away, and the normal
// is off by about d |II(s, u)| <= d |kappa1 - kappa2| / 2: nothing on a plane or sphere, up to 1.4
// degrees on a 60 mm cylinder at d = 3 mm (two lines at different places cannot see the surface's
// twist). Noise sigma gives a slope error of about sigma / (r sqrt(N / 3)) per line.
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "csfa/raycast/ray_caster.h"
#include "csfa/sensor/beam_model.h"
#include "csfa/sensor/sensor.h"

namespace csfa {

struct LineSensorOptions {
  int beams = 10;             // N beams on the line; default 10; [2, 10000]
  double parentRadius = 0.0;  // how far from the target a stored line may be to serve as the parent, mm;
                              // default 0 = 2 * beamRadius (covers steps up to the aperture); >= 0
  bool alwaysCross = false;   // read two crossed lines at every pose (two readings per probe) instead of
                              // using the parent's line; default false
};
void validate(const LineSensorOptions& options);  // throws ParameterError naming the field

class LineSensor final : public Sensor {
 public:
  // `caster` must outlive the sensor. Throws ParameterError on bad options.
  LineSensor(const RayCaster& caster, const BeamModelOptions& beams, const LineSensorOptions& line);
  ~LineSensor() override;
  std::optional<Measurement> measure(const SensorPose& pose) override;
  double standoff() const override;
  std::vector<SensorPose> lastVisitedPoses() const override { return visited_; }
  // RMS distance of the last line's beam points from its fitted profile, mm (NaN for N = 2).
  double lastResidual() const override { return lastResidual_; }
  // Readings whose normal came from a second, crossed line at the same position (no parent found).
  std::size_t crossedReadings() const { return crossed_; }
  // The random streams, the counter and every stored line (so the state grows with the readings).
  std::string saveState() const override;
  void restoreState(const std::string& state) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<SensorPose> visited_;
  double lastResidual_;
  std::size_t crossed_ = 0;
};

}  // namespace csfa
