#pragma once
// The physics every simulated beam sensor shares: a laser distance beam cast from a point of the tool
// along the tool axis, read within a range window with Gaussian noise, and the faults real sensors
// show. The sensors (plane_fit_sensor.h, line_sensor.h, point_sensor.h) differ only in where their
// beams start and how they turn beam points into a surface point and normal.
//
// One beam, in order: cast the ray (first hit within maxRange + 1 mm); if any beam of the reading
// misses, the reading is "no data" (ambient space, as for the tri-laser). Otherwise each beam draws
// its range noise, then the faults decide whether it returns nothing (max incidence, dropout) or a
// wrong range (outlier); any beam that returns nothing or reads outside [minRange, maxRange] makes
// the reading "no data". The sensor believes every beam travels along the tool axis, so the beam point
// is origin + range * axis even when the beam is misaligned.
//
// Random streams: the range noise has its own stream seeded with `seed` (the same draws as TriLaser:
// one per beam of every reading whose beams all hit); misalignment directions, dropouts and outliers
// each draw from their own stream derived from `seed`. Switching one fault on therefore changes no
// other random draw, and with every fault off the readings are those of the fault-free sensor.
#include <cstdint>

namespace csfa {

struct SensorFaults {
  double misalignDeg = 0.0;       // every laser tilted from the tool axis by this angle towards a fixed
                                  // direction drawn once per laser from the seed (a cradle's assembly
                                  // error), degrees; default 0 (off); [0, 90)
  double dropout = 0.0;           // probability that a beam returns nothing; default 0; [0, 1]
  double outliers = 0.0;          // probability that a beam returns a range uniform in the window instead
                                  // of the true one; default 0; [0, 1]
  double maxIncidenceDeg = 90.0;  // a beam whose angle to the true surface normal exceeds this returns
                                  // nothing (weak or specular return), degrees; default 90 (off); (0, 90]
  bool any() const { return misalignDeg > 0.0 || dropout > 0.0 || outliers > 0.0 || maxIncidenceDeg < 90.0; }
};
// Throws ParameterError naming the field (--misalign, --dropout, --outliers, --max-incidence).
void validate(const SensorFaults& faults);

struct BeamModelOptions {
  double beamRadius = 5.0;   // aperture: beam circle radius (tri-laser, point) or half-width (array,
                             // line) about the tool axis, mm; default 5; (0, 100]
  double standoff = 30.0;    // nominal range, mm; default 30 (Panasonic HG-C1030); > 0
  double minRange = 25.0;    // shortest valid reading, mm; default 25; [0, standoff]
  double maxRange = 35.0;    // longest valid reading, mm; default 35; >= standoff
  double noiseSigma = 0.01;  // Gaussian range noise sigma per beam, mm; default 0.01; [0, 2]
  std::uint64_t seed = 1;    // seed of every random stream; same seed and poses give identical readings
  SensorFaults faults;       // all off by default
};
// Throws ParameterError naming the field.
void validate(const BeamModelOptions& options);

}  // namespace csfa
