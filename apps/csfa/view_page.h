#pragma once
// The page `csfa view` writes: one self-contained HTML file (three.js and the viewer script inline, the
// scan as JSON) that opens from disk with no network.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa::cli {

struct ViewProbe {
  Eigen::Vector3d target;  // where the sensor was sent, mm
  bool boundary = false;   // no surface data there (ambient space)
};

struct ViewMetric {
  std::string key;             // "nn", "order", "error"
  std::string label;           // what the values are, with unit
  std::vector<double> values;  // one per point
};

struct ViewScene {
  std::string title;
  std::string meshName;                       // empty when no part is shown
  const TriangleMesh* mesh = nullptr;         // the part, or null
  std::vector<Eigen::Vector3d> points;        // discovered points in discovery order, mm
  std::vector<Eigen::Vector3d> pointNormals;  // per point: surface normal (sensor side), or empty; the
                                              // page hides points whose surface faces away from the camera
  std::vector<std::size_t> pointProbe;        // per point: index of the probe that found it (non-decreasing)
  std::vector<ViewMetric> metrics;            // what the points can be coloured by; the first is shown first
  std::vector<ViewProbe> probes;              // every probe in order
  std::vector<Eigen::Vector3d> probeNormals;  // per probe: surface normal near its target, or empty
  std::optional<double> step;                 // d, mm, when known
};

struct ViewPageOptions {
  std::size_t maxPoints = 200000;  // at most this many points (and probes) are drawn; the rest are
                                   // decimated by a uniform stride, said on the page; default 2e5; >= 1
};

// Throws ParameterError on bad options.
std::string viewPage(const ViewScene& scene, const ViewPageOptions& options);

}  // namespace csfa::cli
