#pragma once
// Where a subcommand's mesh comes from: a file (--mesh FILE [--scale F]) or a built-in test piece
// (--piece NAME). Also the JSON shapes shared by `scan` and `eval`.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "csfa/mesh/triangle_mesh.h"
#include "csfa/metrics/coverage.h"
#include "scan_metrics.h"

namespace csfa::cli {

struct MeshSource {
  std::string file;
  std::string piece;
  double scale = 1.0;

  void addOptions(CLI::App& sub);
  // Loads and validates; warns on stderr about dropped degenerate faces. Throws InputError.
  TriangleMesh load() const;
  // The same, and refuses a part less than one step `step` (mm) across: a file in metres, say, whose
  // part would take one probe or none. Throws InputError naming the size and --scale.
  TriangleMesh load(double step) const;
  // Throws as load(step) does, for a mesh loaded before the step was known (a sweep's shared meshes).
  void checkPartSize(const TriangleMesh& mesh, double step) const;
  std::string describe() const;  // "file.stl" or "piece:bowl"
};

nlohmann::json toJson(const Eigen::Vector3d& v);
nlohmann::json versionsJson();

}  // namespace csfa::cli
