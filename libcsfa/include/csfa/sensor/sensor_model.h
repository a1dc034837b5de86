#pragma once
// Choosing a simulated sensor by name ("trilaser", "array:N", "line:N", "point"), with its range
// window, noise, faults and robust measurement, and building it over any RayCaster.
#include <memory>
#include <string>

#include "csfa/raycast/ray_caster.h"
#include "csfa/sensor/beam_model.h"
#include "csfa/sensor/robust_sensor.h"
#include "csfa/sensor/sensor.h"

namespace csfa {

enum class SensorKind {
  TriLaser,  // three beams on a circle, plane through them (the paper's cradle); the default
  Array,     // N x N grid of beams over the aperture, least-squares plane
  Line,      // N beams on a line, normal from the line and the parent's line (line_sensor.h)
  Point,     // one laser read at three positions around the target (point_sensor.h)
};

struct SensorSpec {
  SensorKind kind = SensorKind::TriLaser;
  int beams = 0;  // N of array:N and line:N, in [2, 100] (array) or [2, 10000] (line); 0 otherwise
};
// "trilaser" | "array:N" | "line:N" | "point"; throws ParameterError naming --sensor otherwise.
SensorSpec parseSensorSpec(const std::string& text);
std::string toString(const SensorSpec& spec);  // the parseable name, e.g. "array:4"
// One paragraph on a sensor kind: aperture, range window, noise, how point and normal are formed, and
// what a reading costs. For --help; `options` supplies the numbers.
std::string describe(SensorKind kind, const BeamModelOptions& options = {});

struct SensorModelOptions {
  SensorSpec spec;         // which sensor; default trilaser
  BeamModelOptions beams;  // aperture, window, noise sigma, seed, faults (beam_model.h)
  bool robust = false;     // wrap in RobustSensor (robust_sensor.h); default off
  // Used when `robust`. Here both thresholds default to 0 = automatic (robustThresholds()).
  RobustOptions robustOptions{.maxNormalDeviationDeg = 0.0, .maxResidual = 0.0};
  double lineParentRadius = 0.0;  // line sensor: LineSensorOptions::parentRadius, mm; default 0 (auto); >= 0
  bool lineAlwaysCross = false;   // line sensor: two crossed lines per probe (LineSensorOptions)
};
// Throws ParameterError naming the field (--sensor, --beam-radius, --noise, --misalign, ...).
void validate(const SensorModelOptions& options);

// Per-axis standard deviation of the sensor's normal from range noise alone on a plane seen square on,
// degrees: sigma / sqrt(sum of the beams' squared offsets along one tangent axis) (for the line, that
// of its slope).
double normalNoiseDeg(const SensorModelOptions& options);
// The robust options makeSensor() uses: a 0 threshold becomes automatic, the normal check
// max(10 degrees, 4 normalNoiseDeg()) (so that noise alone fails it for 1 reading in 3000) and the
// residual check 0.1 mm + 4 noise sigma. Record these in a run's configuration.
RobustOptions robustThresholds(const SensorModelOptions& options);

// The sensor `options` describe, over `caster` (which must outlive it). With every fault off and
// robust off, "trilaser" reads exactly what TriLaser reads for the same window, noise and seed.
std::unique_ptr<Sensor> makeSensor(const RayCaster& caster, const SensorModelOptions& options);

}  // namespace csfa
