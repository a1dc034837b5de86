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
  std::string describe() const;  // "file.stl" or "piece:bowl"
};

nlohmann::json toJson(const Eigen::Vector3d& v);
nlohmann::json versionsJson();

}  // namespace csfa::cli
