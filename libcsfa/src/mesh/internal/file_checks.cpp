#include "mesh/internal/file_checks.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "csfa/error.h"
#include "io/internal/ply_header.h"

namespace csfa::mesh_internal {

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& reason) {
  throw MeshError(what + ": cannot parse: " + reason);
}

std::string lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// Shown in a message: at most 60 characters, control bytes as '.'.
std::string excerpt(std::string_view text) {
  std::string out(text.substr(0, 60));
  for (char& c : out)
    if (std::iscntrl(static_cast<unsigned char>(c))) c = '.';
  return text.size() > 60 ? out + "..." : out;
}

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool isNumber(std::string_view token) {
  const std::string text(token);
  char* end = nullptr;
  std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size();
}

bool parseInteger(std::string_view token, std::int64_t& value) {
  const auto r = std::from_chars(token.data(), token.data() + token.size(), value);
  return r.ec == std::errc() && r.ptr == token.data() + token.size();
}

std::uint64_t saturatingMulAdd(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  constexpr auto kMax = std::numeric_limits<std::uint64_t>::max();
  if (b != 0 && a > kMax / b) return kMax;
  return a * b > kMax - c ? kMax : a * b + c;
}

// --- STL ------------------------------------------------------------------------------------------

bool looksLikeText(std::string_view head) {
  return std::none_of(head.begin(), head.end(), [](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return c == 0x7F || (c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v');
  });
}

// Decides binary or ASCII the way assimp does (exact binary size first, else "solid"), but in 64 bits:
// assimp's 32-bit size arithmetic accepts a triangle count that wraps around to the file size.
void checkStl(const std::filesystem::path& path, std::uint64_t size, const std::string& what) {
  std::array<char, 512> buf{};
  std::ifstream in(path, std::ios::binary);
  in.read(buf.data(), buf.size());
  const std::string_view head(buf.data(), static_cast<std::size_t>(in.gcount()));
  if (head.size() >= 2 && static_cast<unsigned char>(head[0]) == 0x1F &&
      static_cast<unsigned char>(head[1]) == 0x8B)
    fail(what, "gzip-compressed, not an STL file: decompress it first (gunzip)");
  if (head.rfind("PK\x03\x04", 0) == 0) fail(what, "a zip archive, not an STL file: extract the STL first");
  std::uint64_t triangles = 0;
  if (size >= 84) {
    for (int i = 3; i >= 0; --i) triangles = triangles << 8 | static_cast<unsigned char>(head[80 + i]);
    if (84 + 50 * triangles == size) return;  // binary STL
    if (static_cast<std::uint32_t>(84 + 50 * triangles) == static_cast<std::uint32_t>(size))
      fail(what, "binary STL header claims " + std::to_string(triangles) + " triangles, more than the " +
                     std::to_string(size) + "-byte file can hold");
  }
  const std::size_t first = head.find_first_not_of(" \t\r\n");
  const bool solid = first != std::string_view::npos && head.substr(first, 5) == "solid";
  if (solid && looksLikeText(head)) return;  // ASCII STL: assimp parses it
  if (size < 84)
    fail(
        what,
        "not an STL file: " + std::to_string(size) +
            " bytes, too short for a binary STL (84-byte header) and not an ASCII STL (begins with 'solid')");
  fail(what, "binary STL header claims " + std::to_string(triangles) + " triangles (" +
                 std::to_string(84 + 50 * triangles) + " bytes) but the file has " + std::to_string(size) +
                 " bytes: truncated, or not an STL file");
}

// --- PLY ------------------------------------------------------------------------------------------

void checkPly(const std::filesystem::path& path, std::uint64_t size, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  io_internal::PlyHeader h;
  try {
    h = io_internal::readPlyHeader(in, size, what);
  } catch (const InputError& e) {  // "<what>: <reason>"
    fail(what, std::string(e.what()).substr(what.size() + 2));
  }
  if (h.format != io_internal::PlyFormat::kAscii) return;
  // ASCII: one record per line, so a truncated file is found before assimp "repairs" it.
  std::uint64_t records = 0;
  for (const io_internal::PlyElement& e : h.elements) records += e.count;
  std::uint64_t lines = 0;
  try {
    lines = io_internal::countDataLines(in, what);
  } catch (const InputError& e) {
    fail(what, std::string(e.what()).substr(what.size() + 2));
  }
  if (lines < records)
    fail(what, "truncated: the header declares " + std::to_string(records) +
                   " records (one per line), the file has " + std::to_string(lines));
}

// --- OFF and OBJ: line by line --------------------------------------------------------------------

// OFF lines as assimp's reader sees them. Before the counts, comment ('#') and blank lines are skipped
// (as assimp does); in the vertex and face data assimp only skips empty lines and would read a comment
// or a line of spaces as a vertex "0 0 0", stops at a NUL byte and cuts lines at 4096 bytes, so those
// are refused here rather than read differently from assimp.
class OffLines {
 public:
  OffLines(const std::filesystem::path& path, const std::string& what)
      : in_(path, std::ios::binary), what_(what) {}
  bool nextHeaderLine(std::string& line) {
    while (read(line)) {
      if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
      if (!tokens(line).empty()) return true;
    }
    return false;
  }
  bool nextDataLine(std::string& line) {
    while (read(line)) {
      if (line.empty()) continue;
      if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
      // Blank by std::isspace, which is what tokens() splits on ("\r" alone is blank too).
      if (tokens(line).empty())
        fail(what_,
             "line " + std::to_string(number_) + ": blank or comment line inside the vertex and face data");
      return true;
    }
    return false;
  }
  std::size_t number() const { return number_; }

 private:
  bool read(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++number_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find('\0') != std::string::npos)
      fail(what_, "line " + std::to_string(number_) + ": NUL byte in an OFF file");
    if (line.size() > 4000) fail(what_, "line " + std::to_string(number_) + ": longer than 4000 characters");
    return true;
  }
  std::ifstream in_;
  std::string what_;
  std::size_t number_ = 0;
};

struct OffCounts {
  std::int64_t vertices = 0, faces = 0;
};

// "[ST][C][N][4]OFF" (texture, colour, normal, homogeneous variants), optional as in assimp.
bool isOffKeyword(std::string_view t) {
  if (t.rfind("ST", 0) == 0) t.remove_prefix(2);
  for (const char c : {'C', 'N', '4'})
    if (!t.empty() && t.front() == c) t.remove_prefix(1);
  return t == "OFF";
}

// The optional header keyword and the counts line "VERTICES FACES EDGES": exactly three integers,
// since assimp takes whatever number follows the face count as the edge count, even on the next line.
OffCounts readOffCounts(OffLines& lines, const std::string& what) {
  std::string line;
  if (!lines.nextHeaderLine(line)) fail(what, "empty OFF file");
  std::vector<std::string_view> t = tokens(line);
  std::int64_t ignored = 0;
  if (!parseInteger(t[0], ignored)) {
    if (t[0] == "nOFF" || (t[0].size() > 3 && t[0].substr(t[0].size() - 4) == "nOFF"))
      fail(what, "OFF files with a dimension (nOFF) are not supported");
    if (!isOffKeyword(t[0])) fail(what, "not an OFF file: '" + excerpt(t[0]) + "' is not an OFF header");
    if (std::find(t.begin(), t.end(), "BINARY") != t.end()) fail(what, "binary OFF files are not supported");
    t.erase(t.begin());
  }
  std::vector<std::string> counts(t.begin(), t.end());
  if (counts.empty()) {
    if (!lines.nextHeaderLine(line)) fail(what, "OFF file ends before the vertex and face counts");
    for (const auto tok : tokens(line)) counts.emplace_back(tok);
  }
  OffCounts c;
  std::int64_t edges = 0;
  if (counts.size() != 3 || !parseInteger(counts[0], c.vertices) || !parseInteger(counts[1], c.faces) ||
      !parseInteger(counts[2], edges))
    fail(what, "line " + std::to_string(lines.number()) +
                   ": malformed OFF counts (expected three integers 'VERTICES FACES EDGES')");
  if (c.vertices < 0 || c.faces < 0 || edges < 0)
    fail(what, "line " + std::to_string(lines.number()) + ": negative count in the OFF header");
  return c;
}

void checkOffFace(std::string_view line, std::int64_t face, std::int64_t vertices, const std::string& what) {
  const std::vector<std::string_view> t = tokens(line);
  std::int64_t n = 0;
  if (!parseInteger(t[0], n) || n < 1)
    fail(what,
         "face " + std::to_string(face) + ": '" + excerpt(line) + "' does not start with its vertex count");
  if (n > 9)  // assimp drops such faces without a word
    fail(what, "face " + std::to_string(face) + " has " + std::to_string(n) +
                   " vertices; OFF faces of more than 9 vertices are not supported");
  if (std::int64_t(t.size()) - 1 < n)
    fail(what, "face " + std::to_string(face) + " lists fewer than the " + std::to_string(n) +
                   " vertex indices it announces");
  for (std::int64_t k = 1; k <= n; ++k) {
    std::int64_t v = 0;
    if (!parseInteger(t[k], v))
      fail(what, "face " + std::to_string(face) + ": vertex index '" + excerpt(t[k]) + "' is not an integer");
    if (v < 0)
      fail(what, "face " + std::to_string(face) + " has the negative vertex index " + std::to_string(v) +
                     " (OFF indices count from 0)");
    if (v >= vertices)
      fail(what, "face " + std::to_string(face) + ": vertex index " + std::to_string(v) +
                     " out of range (the file has " + std::to_string(vertices) +
                     " vertices, numbered from 0)");
  }
}

void checkOff(const std::filesystem::path& path, std::uint64_t size, const std::string& what) {
  OffLines lines(path, what);
  const OffCounts c = readOffCounts(lines, what);
  // A vertex takes at least "0 0 0\n", a face at least "0\n".
  const std::uint64_t need =
      saturatingMulAdd(std::uint64_t(c.vertices), 6, saturatingMulAdd(std::uint64_t(c.faces), 2, 0));
  if (need > size + 1)
    fail(what, "the OFF header claims " + std::to_string(c.vertices) + " vertices and " +
                   std::to_string(c.faces) + " faces, more than the " + std::to_string(size) +
                   "-byte file can hold");
  std::string line;
  for (std::int64_t v = 0; v < c.vertices; ++v) {
    if (!lines.nextDataLine(line))
      fail(what, "truncated: the header's number of vertices is " + std::to_string(c.vertices) +
                     ", the file has " + std::to_string(v));
    const std::vector<std::string_view> t = tokens(line);
    if (t.size() < 3 || !isNumber(t[0]) || !isNumber(t[1]) || !isNumber(t[2]))
      fail(what, "line " + std::to_string(lines.number()) + ": malformed vertex '" + excerpt(line) +
                     "' (expected X Y Z)");
  }
  for (std::int64_t f = 0; f < c.faces; ++f) {
    if (!lines.nextDataLine(line))
      fail(what, "truncated: the header's number of faces is " + std::to_string(c.faces) + ", the file has " +
                     std::to_string(f));
    checkOffFace(line, f, c.vertices, what);
  }
}

// "v X Y Z [W]" or "v X Y Z R G B": three to six numbers. Lines ending in '\' continue on the next.
void checkObj(const std::filesystem::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  std::string line, part;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    const std::size_t first = ++number;
    while (!line.empty() && (line.back() == '\\' || line.back() == '\r')) {
      const bool continued = line.back() == '\\';
      line.pop_back();
      if (continued && std::getline(in, part)) {
        ++number;
        line += " " + part;
      }
    }
    const std::vector<std::string_view> t = tokens(line);
    if (t.empty() || t[0] != "v") continue;
    const bool numbers = std::all_of(t.begin() + 1, t.end(), isNumber);
    if (t.size() < 4 || t.size() > 7 || !numbers)
      fail(what, "line " + std::to_string(first) + ": malformed vertex line '" + excerpt(line) +
                     "' (expected 'v X Y Z' with numbers)");
  }
}

}  // namespace

void checkFileStructure(const std::filesystem::path& path) {
  const std::string what = path.string();
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) fail(what, "cannot be read: " + ec.message());
  const std::string ext = lowercase(path.extension().string());
  if (ext == ".stl") checkStl(path, size, what);
  if (ext == ".ply") checkPly(path, size, what);
  if (ext == ".off") checkOff(path, size, what);
  if (ext == ".obj") checkObj(path, what);
}

}  // namespace csfa::mesh_internal
