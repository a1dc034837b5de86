#include "mesh/internal/assimp_import.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/DefaultLogger.hpp>
#include <assimp/Importer.hpp>
#include <assimp/LogStream.hpp>
#include <cctype>
#include <mutex>
#include <string>
#include <vector>

#include "csfa/error.h"

namespace csfa::mesh_internal {

namespace {

// assimp's logger is a process-wide singleton, so imports are serialised. Loading meshes is rare and
// slow compared with the lock.
std::mutex& importMutex() {
  static std::mutex mutex;
  return mutex;
}

// Collects the text of assimp's error messages. Some importers report a damaged file only through the
// logger and return a "repaired" scene (OFF: vertex indices clamped, missing faces left empty).
class ErrorCollector : public Assimp::LogStream {
 public:
  void write(const char* message) override { messages.emplace_back(message); }
  std::vector<std::string> messages;
};

// Attaches an ErrorCollector for the lifetime of one import and restores the logger afterwards.
class ScopedErrorCapture {
 public:
  ScopedErrorCapture() {
    if (Assimp::DefaultLogger::isNullLogger()) {
      // No default streams: nothing goes to a log file or the console.
      Assimp::DefaultLogger::create("", Assimp::Logger::NORMAL, 0);
      createdLogger_ = true;
    }
    Assimp::DefaultLogger::get()->attachStream(&collector_, Assimp::Logger::Err);
  }
  ~ScopedErrorCapture() {
    // Detaching hands ownership of the stream back to us, so the logger never deletes `collector_`.
    Assimp::DefaultLogger::get()->detachStream(&collector_, Assimp::Logger::Err);
    if (createdLogger_) Assimp::DefaultLogger::kill();
  }
  ScopedErrorCapture(const ScopedErrorCapture&) = delete;
  ScopedErrorCapture& operator=(const ScopedErrorCapture&) = delete;

  // First error message without the logger's "Error, T0: " prefix, or "" when there was none.
  std::string firstError() const {
    if (collector_.messages.empty()) return {};
    std::string text = collector_.messages.front();
    if (text.rfind("Error, T", 0) == 0) {
      const auto colon = text.find(": ");
      if (colon != std::string::npos) text.erase(0, colon + 2);
    }
    return condenseMessage(text);
  }

 private:
  ErrorCollector collector_;
  bool createdLogger_ = false;
};

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& reason) {
  throw MeshError(path.string() + ": " + reason);
}

// aiProcess_Triangulate asserts (aborting the process) on a face without indices, which is what
// assimp's PLY reader produces for a truncated file; so faces are checked before triangulating.
void checkFaces(const aiScene& scene, const std::filesystem::path& path) {
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices == 0 || face.mIndices == nullptr)
        fail(path, "cannot parse: face " + std::to_string(f) + " has no vertex indices (truncated file?)");
      for (unsigned k = 0; k < face.mNumIndices; ++k)
        if (face.mIndices[k] >= mesh.mNumVertices)
          fail(path, "cannot parse: face " + std::to_string(f) + " references vertex " +
                         std::to_string(face.mIndices[k]) + " but there are only " +
                         std::to_string(mesh.mNumVertices) + " vertices");
    }
  }
}

void appendMesh(const aiMesh& mesh, const aiMatrix4x4& transform, ImportedSoup& soup) {
  const auto base = static_cast<std::uint32_t>(soup.mesh.vertices.size());
  // Copied untouched under the identity (the usual case): a product with a zero matrix entry would
  // turn one NaN or infinite coordinate into NaN everywhere and garble the error message.
  const aiMatrix4x4 one;
  bool identity = true;  // exact comparison, unlike aiMatrix4x4::IsIdentity()
  for (unsigned row = 0; row < 4; ++row)
    identity = identity && std::equal(transform[row], transform[row] + 4, one[row]);
  for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
    const aiVector3D& p = mesh.mVertices[v];
    if (identity) {
      soup.mesh.vertices.emplace_back(p.x, p.y, p.z);
      continue;
    }
    const auto& t = transform;
    soup.mesh.vertices.emplace_back(
        double(t.a1) * p.x + double(t.a2) * p.y + double(t.a3) * p.z + double(t.a4),
        double(t.b1) * p.x + double(t.b2) * p.y + double(t.b3) * p.z + double(t.b4),
        double(t.c1) * p.x + double(t.c2) * p.y + double(t.c3) * p.z + double(t.c4));
  }
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (face.mNumIndices != 3) {
      ++soup.skippedNonTriangles;
      continue;
    }
    soup.mesh.faces.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
  }
}

void appendNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent, std::vector<bool>& used,
                ImportedSoup& soup) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    const unsigned m = node.mMeshes[i];
    if (m >= scene.mNumMeshes) continue;
    appendMesh(*scene.mMeshes[m], transform, soup);
    used[m] = true;
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c)
    appendNode(scene, *node.mChildren[c], transform, used, soup);
}

}  // namespace

std::string condenseMessage(const std::string& message) {
  std::string out;
  bool space = false;
  for (const char ch : message) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isspace(c) || std::iscntrl(c)) {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += ch;
  }
  // assimp quotes the rest of the file after a bad token, control characters shown as '?': keep the
  // token ("Cannot parse string \"abc?endloop?...\"" -> "abc").
  if (const auto open = out.find('"'); open != std::string::npos) {
    const auto close = out.find('"', open + 1);
    const auto mark = out.find('?', open + 1);
    if (mark != std::string::npos && (close == std::string::npos || mark < close))
      out.erase(mark, close == std::string::npos ? std::string::npos : close - mark);
  }
  if (out.rfind("Cannot parse string \"", 0) == 0 && out.find("as a real number") != std::string::npos)
    out = "'" + out.substr(21, out.find_first_of("\" ", 21) - 21) + "' is not a number";
  constexpr std::size_t kMaxLength = 160;
  if (out.size() > kMaxLength) out = out.substr(0, kMaxLength) + "...";
  return out;
}

ImportedSoup importWithAssimp(const std::filesystem::path& path) {
  std::lock_guard lock(importMutex());
  ScopedErrorCapture capture;
  Assimp::Importer importer;
  // Triangulation runs after checkFaces(); nothing else is wanted (welding is done by csfa by exact
  // position; assimp's JoinIdenticalVertices would keep STL's per-facet normals apart).
  const aiScene* scene = importer.ReadFile(path.string(), 0);
  if (scene == nullptr) {
    const std::string reason = condenseMessage(importer.GetErrorString());
    fail(path, "cannot parse: " + (reason.empty() ? std::string("unknown assimp error") : reason));
  }
  if (const std::string logged = capture.firstError(); !logged.empty()) fail(path, "cannot parse: " + logged);
  checkFaces(*scene, path);
  scene = importer.ApplyPostProcessing(aiProcess_Triangulate);
  if (scene == nullptr) fail(path, "cannot parse: " + condenseMessage(importer.GetErrorString()));

  ImportedSoup soup;
  std::vector<bool> used(scene->mNumMeshes, false);
  if (scene->mRootNode != nullptr) appendNode(*scene, *scene->mRootNode, aiMatrix4x4(), used, soup);
  for (unsigned m = 0; m < scene->mNumMeshes; ++m)
    if (!used[m]) appendMesh(*scene->mMeshes[m], aiMatrix4x4(), soup);
  return soup;
}

}  // namespace csfa::mesh_internal
