#include "csfa/io/raster_files.h"

#include <charconv>
#include <fstream>
#include <string>

#include "csfa/error.h"

namespace csfa {
namespace {

void number(std::string& out, double v) {
  char tmp[64];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::fixed, 6);
  out.append(tmp, r.ptr);
}

void vec3(std::string& out, const Eigen::Vector3d& v, char sep) {
  number(out, v.x());
  out += sep;
  number(out, v.y());
  out += sep;
  number(out, v.z());
}

void write(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path.string() + ": cannot open for writing");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) throw InputError(path.string() + ": write failed");
}

}  // namespace

void writeRasterCsv(const std::filesystem::path& path, const RasterPath& r) {
  std::string text = "x,y,z,nx,ny,nz\n";
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    vec3(text, r.points[i], ',');
    text += ',';
    vec3(text, r.normals[i], ',');
    text += '\n';
  }
  write(path, text);
}

void writeRasterPly(const std::filesystem::path& path, const RasterPath& r, double spacing) {
  const std::size_t n = r.points.size();
  std::string text =
      "ply\nformat ascii 1.0\ncomment csfa raster path: waypoints joined in driving order, mm\n"
      "element vertex " +
      std::to_string(n) +
      "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement edge " +
      std::to_string(n > 0 ? n - 1 : 0) + "\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  for (std::size_t i = 0; i < n; ++i) {
    vec3(text, r.points[i], ' ');
    text += ' ';
    vec3(text, r.normals[i], ' ');
    const bool jump = i > 0 && (r.points[i] - r.points[i - 1]).norm() > 2.0 * spacing;
    text += jump ? " 255 0 0\n" : " 255 220 0\n";
  }
  for (std::size_t i = 1; i < n; ++i) text += std::to_string(i - 1) + ' ' + std::to_string(i) + '\n';
  write(path, text);
}

}  // namespace csfa
