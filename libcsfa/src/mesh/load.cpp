#include "csfa/mesh/load.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "csfa/error.h"
#include "mesh/internal/assimp_import.h"
#include "mesh/internal/file_checks.h"

namespace csfa {

namespace {

// A face counts as zero-area when its height over the longest edge is below this fraction of that edge:
// exact zeros plus collinear vertices whose cross product is only rounding noise. Such faces have no
// usable normal.
constexpr double kDegenerateRelativeArea = 1e-10;

[[noreturn]] void fail(const std::string& what, const std::string& reason) {
  throw MeshError(what + ": " + reason);
}

std::string formatPoint(const Eigen::Vector3d& p) {
  std::ostringstream out;
  out << '(' << p.x() << ", " << p.y() << ", " << p.z() << ')';
  return out.str();
}

bool isDegenerate(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  return (b - a).cross(c - a).norm() <= kDegenerateRelativeArea * longest;
}

void checkIndices(const TriangleMesh& mesh, const std::string& what) {
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    for (const std::uint32_t v : mesh.faces[f])
      if (v >= mesh.vertices.size())
        fail(what, "face " + std::to_string(f) + " references vertex " + std::to_string(v) +
                       " but there are only " + std::to_string(mesh.vertices.size()) + " vertices");
}

enum class VertexNumbers { kShown, kHidden };

// `numbers`: kHidden for an imported file, whose vertex numbering is assimp's (one per STL facet corner),
// not the file's.
void checkFinite(const TriangleMesh& mesh, const std::string& what, const std::string& context,
                 VertexNumbers numbers) {
  std::size_t bad = 0, first = 0;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (!mesh.vertices[v].allFinite() && bad++ == 0) first = v;
  if (bad == 0) return;
  std::string example = formatPoint(mesh.vertices[first]);
  if (numbers == VertexNumbers::kShown) example = "vertex " + std::to_string(first) + " = " + example;
  fail(what, "non-finite coordinates" + context + " (NaN or infinity) at " + std::to_string(bad) +
                 (bad == 1 ? " vertex" : " vertices") + ", e.g. " + example);
}

// Gives every distinct position one index (exact comparison; -0 and +0 are the same position).
void weld(TriangleMesh& mesh) {
  std::map<std::array<double, 3>, std::uint32_t> index;
  std::vector<std::uint32_t> remap(mesh.vertices.size());
  std::vector<Eigen::Vector3d> welded;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3d& p = mesh.vertices[v];
    const auto [it, inserted] =
        index.try_emplace({p.x(), p.y(), p.z()}, static_cast<std::uint32_t>(welded.size()));
    if (inserted) welded.push_back(p);
    remap[v] = it->second;
  }
  for (auto& face : mesh.faces)
    for (auto& v : face) v = remap[v];
  mesh.vertices = std::move(welded);
}

std::size_t dropDegenerateFaces(TriangleMesh& mesh) {
  const std::size_t before = mesh.faces.size();
  std::erase_if(mesh.faces, [&](const std::array<std::uint32_t, 3>& t) {
    return t[0] == t[1] || t[1] == t[2] || t[2] == t[0] ||
           isDegenerate(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
  });
  return before - mesh.faces.size();
}

void removeUnreferencedVertices(TriangleMesh& mesh) {
  constexpr auto kUnused = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> remap(mesh.vertices.size(), kUnused);
  for (const auto& face : mesh.faces)
    for (const std::uint32_t v : face) remap[v] = 0;
  std::vector<Eigen::Vector3d> kept;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (remap[v] != kUnused) {
      remap[v] = static_cast<std::uint32_t>(kept.size());
      kept.push_back(mesh.vertices[v]);
    }
  for (auto& face : mesh.faces)
    for (auto& v : face) v = remap[v];
  mesh.vertices = std::move(kept);
}

void checkManifoldEdges(const TriangleMesh& mesh, const std::string& what) {
  std::map<std::array<std::uint32_t, 2>, int> uses;
  for (const auto& t : mesh.faces)
    for (int i = 0; i < 3; ++i) ++uses[{std::min(t[i], t[(i + 1) % 3]), std::max(t[i], t[(i + 1) % 3])}];
  std::size_t bad = 0;
  std::array<std::uint32_t, 2> example{};
  int exampleUses = 0;
  for (const auto& [edge, count] : uses)
    if (count > 2 && bad++ == 0) {
      example = edge;
      exampleUses = count;
    }
  if (bad > 0)
    fail(what, std::to_string(bad) + " non-manifold " + (bad == 1 ? "edge" : "edges") +
                   " (shared by more than two faces), e.g. edge " + formatPoint(mesh.vertices[example[0]]) +
                   "-" + formatPoint(mesh.vertices[example[1]]) + " is shared by " +
                   std::to_string(exampleUses) + " faces");
}

std::string lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// Existence, kind, format and permissions, checked before assimp sees the file so that each gets its
// own message (assimp reports all of them as "Unable to open file").
void checkFile(const std::filesystem::path& path) {
  const std::string what = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) fail(what, "no such file");
  if (ec) fail(what, "cannot be read: " + ec.message());
  if (std::filesystem::is_directory(status)) fail(what, "cannot be read: is a directory, not a mesh file");
  const std::string ext = lowercase(path.extension().string());
  if (ext != ".stl" && ext != ".obj" && ext != ".ply" && ext != ".off")
    fail(what, "unknown mesh format '" + path.extension().string() + "' (expected STL, OBJ, PLY or OFF)");
  std::FILE* file = std::fopen(what.c_str(), "rb");
  if (file == nullptr) fail(what, std::string("cannot be read: ") + std::strerror(errno));
  std::fclose(file);
}

void putU16(std::ostream& out, std::uint16_t value) {
  const char bytes[2] = {static_cast<char>(value & 0xff), static_cast<char>(value >> 8)};
  out.write(bytes, 2);
}

void putU32(std::ostream& out, std::uint32_t value) {
  const char bytes[4] = {static_cast<char>(value & 0xff), static_cast<char>((value >> 8) & 0xff),
                         static_cast<char>((value >> 16) & 0xff), static_cast<char>(value >> 24)};
  out.write(bytes, 4);
}

// Little-endian IEEE-754 single precision, as the STL format requires.
void putVector(std::ostream& out, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) putU32(out, std::bit_cast<std::uint32_t>(static_cast<float>(v[i])));
}

}  // namespace

LoadResult validateMesh(TriangleMesh mesh, const std::string& what) {
  LoadResult result;
  result.inputVertices = mesh.vertices.size();
  if (mesh.faces.empty()) fail(what, "no faces");
  checkIndices(mesh, what);
  checkFinite(mesh, what, "", VertexNumbers::kShown);
  // Beyond this a face's area (a product of two coordinates) and the distances squared overflow: every
  // face would look degenerate.
  constexpr double kLargest = 1e150;
  double largest = 0.0;
  for (const Eigen::Vector3d& v : mesh.vertices) largest = std::max(largest, v.cwiseAbs().maxCoeff());
  if (largest > kLargest)
    fail(what, "coordinates up to " + formatNumber(largest) + " mm, beyond the " + formatNumber(kLargest) +
                   " mm that areas and distances can be computed with: is it in another unit?");
  weld(mesh);
  result.droppedDegenerateFaces = dropDegenerateFaces(mesh);
  if (mesh.faces.empty())
    fail(what, "only degenerate faces (all " + std::to_string(result.droppedDegenerateFaces) +
                   " faces have zero area)");
  removeUnreferencedVertices(mesh);
  checkManifoldEdges(mesh, what);
  result.mesh = std::move(mesh);
  return result;
}

LoadResult loadMesh(const std::filesystem::path& path, const LoadOptions& options) {
  if (!std::isfinite(options.scale) || options.scale <= 0.0) {
    throw ParameterError("scale", "must be a finite number > 0, got " + formatNumber(options.scale));
  }
  checkFile(path);
  mesh_internal::checkFileStructure(path);
  const std::string what = path.string();
  mesh_internal::ImportedSoup soup = mesh_internal::importWithAssimp(path);
  TriangleMesh& mesh = soup.mesh;
  if (mesh.faces.empty()) fail(what, "no faces");
  // In the file's own units first, so that the message says what is wrong with the file.
  checkFinite(mesh, what, "", VertexNumbers::kHidden);
  if (options.scale != 1.0) {
    for (auto& v : mesh.vertices) v *= options.scale;
    std::ostringstream context;
    context << " after --scale " << options.scale;
    checkFinite(mesh, what, context.str(), VertexNumbers::kHidden);
  }
  return validateMesh(std::move(mesh), what);
}

void writeStl(const TriangleMesh& mesh, const std::filesystem::path& path) {
  const std::string what = path.string();
  checkIndices(mesh, what);
  if (mesh.faces.size() > std::numeric_limits<std::uint32_t>::max())
    fail(what, "too many faces for binary STL (" + std::to_string(mesh.faces.size()) + ")");
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(what + ": cannot write: " + std::strerror(errno));
    // Fixed header; it must not begin with "solid", which readers take as the mark of ASCII STL.
    std::array<char, 80> header{};
    constexpr char kHeader[] = "binary STL written by csfa (mm)";
    std::memcpy(header.data(), kHeader, sizeof kHeader - 1);
    out.write(header.data(), header.size());
    putU32(out, static_cast<std::uint32_t>(mesh.faces.size()));
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      putVector(out, faceNormal(mesh, f));
      for (const std::uint32_t v : mesh.faces[f]) putVector(out, mesh.vertices[v]);
      putU16(out, 0);  // attribute byte count
    }
    out.flush();
    if (out) return;
  }
  // No partial output on failure.
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
  throw InputError(what + ": cannot write: write failed");
}

}  // namespace csfa
