#include "mesh_source.h"

#include "command.h"
#include "csfa/error.h"
#include "csfa/io/versions.h"
#include "csfa/mesh/load.h"
#include "csfa/meshes/test_pieces.h"
#include "option_binding.h"
#include "part_size.h"

namespace csfa::cli {

void MeshSource::addOptions(CLI::App& sub) {
  auto* m = sub.add_option("--mesh", file, "Mesh file (STL, OBJ, PLY, OFF), mm unless --scale");
  auto* p =
      sub.add_option("--piece", piece, "A built-in test piece instead of a file (see `csfa mesh --list`)");
  m->excludes(p);
  sub.add_option("--scale", scale, "Factor from file units to mm (STL has no units)")->default_val(1.0);
  bindKeyOnly("scale");  // loadMesh's errors name it by its key
}

TriangleMesh MeshSource::load() const {
  if (!piece.empty()) {
    if (scale != 1.0) throw ParameterError("--scale applies to --mesh files, not to --piece");
    return meshes::makePiece(piece);
  }
  if (file.empty()) throw ParameterError("give --mesh FILE or --piece NAME");
  LoadResult r = loadMesh(file, {scale});
  if (r.droppedDegenerateFaces > 0)
    progress("warning: " + file + ": dropped " + std::to_string(r.droppedDegenerateFaces) +
             " degenerate faces");
  return std::move(r.mesh);
}

TriangleMesh MeshSource::load(double step) const {
  TriangleMesh mesh = load();
  checkPartSize(mesh, step);
  return mesh;
}

void MeshSource::checkPartSize(const TriangleMesh& mesh, double step) const {
  cli::checkPartSize(mesh, step, describe(),
                     piece.empty() ? "--scale converts to mm (1000 from m, 25.4 from in)" : "");
}

std::string MeshSource::describe() const { return piece.empty() ? file : "piece:" + piece; }

nlohmann::json toJson(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

nlohmann::json versionsJson() {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, version] : libraryVersions()) j[name] = version;
  return j;
}

}  // namespace csfa::cli
