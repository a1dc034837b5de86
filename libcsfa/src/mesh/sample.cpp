#include "csfa/mesh/sample.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "csfa/error.h"

namespace csfa {

namespace {

// Uniform in [0, 1) from the top 53 bits of one mt19937_64 draw. The engine's output sequence is fixed
// by the C++ standard but std::uniform_real_distribution's mapping is not, so samples would otherwise
// differ between standard libraries.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

SurfaceSamples sampleSurface(const TriangleMesh& mesh, const SampleOptions& options) {
  if (options.count < 1)
    throw ParameterError("sample count must be >= 1 (got " + std::to_string(options.count) + ")");

  // cumulative[f] = area of faces 0..f; a face is chosen with probability area / total. Zero-area faces
  // have empty intervals and are never chosen.
  std::vector<double> cumulative(mesh.faces.size());
  double total = 0.0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    total += faceArea(mesh, f);
    cumulative[f] = total;
  }
  if (!(total > 0.0) || !std::isfinite(total))
    throw MeshError("cannot sample the surface: the mesh has no faces of positive finite area");

  std::mt19937_64 rng(options.seed);
  SurfaceSamples samples;
  samples.points.reserve(options.count);
  if (options.normals) samples.normals.reserve(options.count);
  for (std::size_t i = 0; i < options.count; ++i) {
    const double target = uniform01(rng) * total;
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
    const auto f = static_cast<std::size_t>(
        std::min<std::ptrdiff_t>(it - cumulative.begin(), std::ptrdiff_t(cumulative.size()) - 1));
    // Uniform point in the triangle: with s = sqrt(r1), (1 - s, s (1 - r2), s r2) are barycentric
    // coordinates of density proportional to area (Osada et al. 2002, Eq. 1).
    const double s = std::sqrt(uniform01(rng));
    const double r2 = uniform01(rng);
    const auto& t = mesh.faces[f];
    samples.points.push_back((1.0 - s) * mesh.vertices[t[0]] + s * (1.0 - r2) * mesh.vertices[t[1]] +
                             s * r2 * mesh.vertices[t[2]]);
    if (options.normals) samples.normals.push_back(faceNormal(mesh, f));
  }
  return samples;
}

}  // namespace csfa
