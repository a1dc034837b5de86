#pragma once
// Sensors that read all their beams at once and fit a plane through the beam points: the tri-laser
// (three beams on a circle, the paper's cradle) and the N x N array. The reading is the point where the
// tool axis crosses the plane and the plane's normal, oriented towards the sensor.
//
// Accuracy on a smooth surface without noise: the plane through points of a patch of curvature kappa
// lies off the surface at the axis by the mean sagitta, kappa * mean(rho^2) / 2 with rho the beams'
// distances from the axis: kappa r^2 / 2 for the tri-laser (0.083 mm at r = 5 mm on a 150 mm sphere),
// kappa r^2 (N + 1) / (3 (N - 1)) for the array. The normal is exact on a sphere when the axis is
// along the normal; a tilted axis adds a small second-order error. Range noise sigma gives a point
// error of about sigma / sqrt(beams) and a normal error of about sigma / (r sqrt(beams / 2)) rad.
#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "csfa/raycast/ray_caster.h"
#include "csfa/sensor/beam_model.h"
#include "csfa/sensor/sensor.h"

namespace csfa {

// Beam start points in the tool plane, in units of the beam radius: (a, b) puts a beam at
// origin + r (a x + b y), with (x, y) the paper's Gram-Schmidt tangent frame of the tool axis.
using BeamPattern = std::vector<Eigen::Vector2d>;
// (cos t, sin t), t = 0, 120, 240 degrees: TriLaser's beams (tri_laser.h beamOffsets).
BeamPattern triLaserPattern();
// N x N grid over [-1, 1]^2 (spacing 2 / (N - 1)); N >= 2, throws ParameterError otherwise.
BeamPattern gridPattern(int n);

class PlaneFitSensor final : public Sensor {
 public:
  // `caster` must outlive the sensor. Throws ParameterError on bad options or fewer than 3 beams.
  PlaneFitSensor(const RayCaster& caster, const BeamModelOptions& options, BeamPattern pattern);
  ~PlaneFitSensor() override;
  std::optional<Measurement> measure(const SensorPose& pose) override;
  double standoff() const override;
  // NaN for three beams (an exact fit), else the RMS distance of the beam points from the plane, mm.
  double lastResidual() const override { return lastResidual_; }
  // The random streams (beam_model.h).
  std::string saveState() const override;
  void restoreState(const std::string& state) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double lastResidual_;
};

}  // namespace csfa
