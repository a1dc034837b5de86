#pragma once
// Private machinery of the beam sensors: the random streams, the beam reading with its faults
// (beam_model.h describes the order of events) and the fits.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "csfa/geometry/tangent_frame.h"
#include "csfa/raycast/ray_caster.h"
#include "csfa/sensor/beam_model.h"
#include "sensor/internal/normal_stream.h"
#include "sensor/internal/sensor_state.h"

namespace csfa::internal {

// Independent stream `stream` of a seed (SplitMix64 finaliser over seed and stream index).
std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream);

// Uniform draws in [0, 1) with 53 random bits.
class UniformStream {
 public:
  explicit UniformStream(std::uint64_t seed) : rng_(seed) {}
  double next() { return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0); }
  void save(StateWriter& w) const { w.rng(rng_); }
  void restore(StateReader& r) { r.rng(rng_); }

 private:
  std::mt19937_64 rng_;
};

// One beam to read: where it starts (world, mm) and which physical laser fires it (its misalignment).
struct BeamShot {
  Eigen::Vector3d origin;
  int laser = 0;
};

class BeamRig {
 public:
  // `lasers`: number of physical lasers, each with its own misalignment direction.
  BeamRig(const RayCaster& caster, const BeamModelOptions& options, int lasers);
  const BeamModelOptions& options() const { return options_; }
  // Beam points origin + range * axis (the sensor believes every beam is along the unit `axis`), one
  // per shot, or nothing when the reading has no data. `frame` is tangentFrame(axis): the tool frame in
  // which misalignment directions are fixed.
  std::optional<std::vector<Eigen::Vector3d>> read(const std::vector<BeamShot>& shots,
                                                   const Eigen::Vector3d& axis, const TangentFrame& frame);
  // The random streams' positions (everything a reading changes; the misalignment is fixed by the seed).
  void save(StateWriter& w) const {
    noise_.save(w);
    dropout_.save(w);
    outliers_.save(w);
  }
  void restore(StateReader& r) {
    noise_.restore(r);
    dropout_.restore(r);
    outliers_.restore(r);
  }

 private:
  Eigen::Vector3d direction(int laser, const Eigen::Vector3d& axis, const TangentFrame& frame) const;
  void cast(const std::vector<Ray>& rays, std::vector<std::optional<RayHit>>& hits) const;
  bool beamReturns(const Ray& ray, const RayHit& hit, double& range);

  const RayCaster& caster_;
  BeamModelOptions options_;
  std::vector<Eigen::Vector2d> tilt_;  // per laser: (cos, sin) of its misalignment azimuth in the frame
  double cosTilt_ = 1.0, sinTilt_ = 0.0, cosMaxIncidence_ = 0.0;
  NormalStream noise_;
  UniformStream dropout_, outliers_;
};

// The plane through three points, crossed with the tool axis: TriLaser's arithmetic, bit for bit.
struct AxisPlane {
  Eigen::Vector3d point;   // where origin + s axis meets the plane, mm
  Eigen::Vector3d normal;  // unit, n . axis < 0
};
std::optional<AxisPlane> planeThroughThree(const Eigen::Vector3d (&p)[3], const Eigen::Vector3d& origin,
                                           const Eigen::Vector3d& axis);

// Least-squares plane through n >= 3 points, crossed with the tool axis; rms = RMS point-plane
// distance, mm.
struct AxisPlaneFit {
  AxisPlane plane;
  double rms = 0.0;
};
std::optional<AxisPlaneFit> leastSquaresPlane(const std::vector<Eigen::Vector3d>& points,
                                              const Eigen::Vector3d& origin, const Eigen::Vector3d& axis);

// Least-squares polynomial h(t) = c0 + c1 t + c2 t^2 of `degree` (1 or 2) over samples (t_k, h_k);
// rms = RMS residual (NaN when there are no more samples than coefficients).
struct ProfileFit {
  double c0 = 0.0, c1 = 0.0, c2 = 0.0;
  double rms = 0.0;
};
ProfileFit fitProfile(const std::vector<double>& t, const std::vector<double>& h, int degree);

}  // namespace csfa::internal
