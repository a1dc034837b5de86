#include "csfa/io/curvature_files.h"

#include <cstdio>
#include <string>

#include "csfa/error.h"
#include "csfa/io/scan_files.h"

namespace csfa {

void writeCurvaturePly(const std::filesystem::path& path, const TriangleMesh& mesh,
                       const PrincipalCurvatures& c) {
  const std::size_t nv = mesh.vertices.size();
  if (c.k1.size() != nv || c.k2.size() != nv || c.normals.size() != nv)
    throw InputError(path.string() + ": curvatures computed for a different mesh");
  std::string s =
      "ply\nformat ascii 1.0\ncomment csfa principal curvatures, 1/mm; positive = convex seen from the "
      "normal side\nelement vertex " +
      std::to_string(nv) +
      "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nproperty float k1\nproperty float k2\nproperty float quality\nelement face " +
      std::to_string(mesh.faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  s.reserve(s.size() + nv * 110 + mesh.faces.size() * 24);
  char line[256];
  for (std::size_t v = 0; v < nv; ++v) {
    const Eigen::Vector3d& p = mesh.vertices[v];
    const Eigen::Vector3d& n = c.normals[v];
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f %.6f %.6f %.6e %.6e %.6e\n", p.x(), p.y(), p.z(),
                  n.x(), n.y(), n.z(), c.k1[v], c.k2[v], c.maxAbs(v));
    s += line;
  }
  for (const auto& f : mesh.faces) {
    std::snprintf(line, sizeof line, "3 %u %u %u\n", f[0], f[1], f[2]);
    s += line;
  }
  writeText(path, s);
}

}  // namespace csfa
