#include "csfa/sensor/sensor_model.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>
#include <utility>

#include "csfa/error.h"
#include "csfa/sensor/line_sensor.h"
#include "csfa/sensor/plane_fit_sensor.h"
#include "csfa/sensor/point_sensor.h"

namespace csfa {

namespace {

constexpr const char* kSensorNames = "trilaser, array:N (N in [2, 100]), line:N (N in [2, 10000]) or point";

int parseCount(const std::string& text, const std::string& whole) {
  int n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty())
    throw ParameterError("--sensor '" + whole + "': N must be an integer, expected " + kSensorNames);
  return n;
}

void checkBeams(const SensorSpec& s) {
  const bool ok = s.kind == SensorKind::Array  ? s.beams >= 2 && s.beams <= 100
                  : s.kind == SensorKind::Line ? s.beams >= 2 && s.beams <= 10000
                                               : s.beams == 0;
  if (!ok) throw ParameterError("--sensor " + toString(s) + " is not valid: expected " + kSensorNames);
}

}  // namespace

SensorSpec parseSensorSpec(const std::string& text) {
  SensorSpec s;
  if (text == "trilaser") return s;
  if (text == "point") return SensorSpec{SensorKind::Point, 0};
  for (const auto& [prefix, kind] :
       {std::pair{"array:", SensorKind::Array}, std::pair{"line:", SensorKind::Line}}) {
    const std::string p = prefix;
    if (text.rfind(p, 0) == 0) {
      s = SensorSpec{kind, parseCount(text.substr(p.size()), text)};
      checkBeams(s);
      return s;
    }
  }
  throw ParameterError("--sensor '" + text + "' is unknown: expected " + kSensorNames);
}

std::string toString(const SensorSpec& s) {
  switch (s.kind) {
    case SensorKind::TriLaser:
      return "trilaser";
    case SensorKind::Array:
      return "array:" + std::to_string(s.beams);
    case SensorKind::Line:
      return "line:" + std::to_string(s.beams);
    case SensorKind::Point:
      return "point";
  }
  return "?";
}

std::string describe(SensorKind kind, const BeamModelOptions& o) {
  std::ostringstream w;
  w << "range window " << o.minRange << "-" << o.maxRange << " mm (stand-off " << o.standoff
    << " mm), Gaussian range noise sigma " << o.noiseSigma
    << " mm per beam; a beam that misses or reads outside the window makes the reading 'no data' "
       "(ambient space).";
  const std::string window = w.str();
  std::ostringstream radius;
  radius << o.beamRadius;
  const std::string r = radius.str();
  switch (kind) {
    case SensorKind::TriLaser:
      return "trilaser: three parallel laser distance beams 120 degrees apart on a circle of radius " + r +
             " mm about the tool axis (the paper's cradle); " + window +
             " Normal: the plane through the three beam points; point: where the tool axis crosses it (off "
             "a curved surface by kappa r^2 / 2; three beams tilt the normal by |k1 - k2| r / 4 where the "
             "principal curvatures differ). One reading per probe.";
    case SensorKind::Array:
      return "array:N: N x N parallel beams on a square grid of half-width " + r +
             " mm about the tool axis; " + window +
             " Normal: the least-squares plane through the N^2 beam points; point: where the tool axis "
             "crosses it. The plane-fit residual flags an inconsistent beam. One reading per probe.";
    case SensorKind::Line:
      return "line:N: a line profiler, N parallel beams on a segment of half-width " + r +
             " mm across the tool axis, turned perpendicular to the line read at the parent position; " +
             window +
             " Normal: the fitted line's tangent crossed with the parent line's tangent where the parent "
             "line passes the new point; point: the fitted line's range on the axis. Without a parent (the "
             "first reading, or always with lineAlwaysCross) it reads a second, crossed line at the same "
             "pose (two readings). A step across the parent's line misses the surface's twist: up to "
             "d |k1 - k2| / 2.";
    case SensorKind::Point:
      return "point: a single laser distance beam, read by the robot at three positions 120 degrees apart "
             "on a circle of radius " +
             r + " mm about the tool axis; " + window +
             " Normal: the plane through the three points; point: where the tool axis crosses it. Three "
             "moves per probe, counted in probes, path length and robot time.";
  }
  return "";
}

void validate(const SensorModelOptions& o) {
  checkBeams(o.spec);
  validate(o.beams);
  if (o.robust) validate(robustThresholds(o));
  validate(LineSensorOptions{o.spec.kind == SensorKind::Line ? o.spec.beams : 2, o.lineParentRadius});
}

double normalNoiseDeg(const SensorModelOptions& o) {
  const double r = o.beams.beamRadius;
  const double n = o.spec.beams;
  // Sum over the beams of the squared offset along one tangent axis, mm^2.
  double sumSq = 1.5 * r * r;  // tri-laser and point: r^2 (1 + 2 cos^2 120 deg)
  if (o.spec.kind == SensorKind::Array) sumSq = n * n * r * r * (n + 1) / (3 * (n - 1));
  if (o.spec.kind == SensorKind::Line) sumSq = n * r * r * (n + 1) / (3 * (n - 1));
  return o.beams.noiseSigma / std::sqrt(sumSq) * 180.0 / std::numbers::pi;
}

RobustOptions robustThresholds(const SensorModelOptions& o) {
  RobustOptions r = o.robustOptions;
  if (r.maxNormalDeviationDeg == 0.0)
    r.maxNormalDeviationDeg = std::min(90.0, std::max(10.0, 4.0 * normalNoiseDeg(o)));
  if (r.maxResidual == 0.0) r.maxResidual = 0.1 + 4.0 * o.beams.noiseSigma;
  return r;
}

std::unique_ptr<Sensor> makeSensor(const RayCaster& caster, const SensorModelOptions& o) {
  validate(o);
  std::unique_ptr<Sensor> sensor;
  switch (o.spec.kind) {
    case SensorKind::TriLaser:
      sensor = std::make_unique<PlaneFitSensor>(caster, o.beams, triLaserPattern());
      break;
    case SensorKind::Array:
      sensor = std::make_unique<PlaneFitSensor>(caster, o.beams, gridPattern(o.spec.beams));
      break;
    case SensorKind::Line:
      sensor = std::make_unique<LineSensor>(
          caster, o.beams, LineSensorOptions{o.spec.beams, o.lineParentRadius, o.lineAlwaysCross});
      break;
    case SensorKind::Point:
      sensor = std::make_unique<PointSensor>(caster, o.beams);
      break;
  }
  if (!o.robust) return sensor;
  return std::make_unique<RobustSensor>(std::move(sensor), robustThresholds(o));
}

}  // namespace csfa
