#include "io/internal/ply_header.h"

#include <charconv>
#include <limits>
#include <sstream>

#include "csfa/error.h"

namespace csfa::io_internal {

namespace {

constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();

std::uint64_t saturatingMul(std::uint64_t a, std::uint64_t b) {
  return b != 0 && a > kSaturated / b ? kSaturated : a * b;
}

// Any byte below 0x20 but the tab, or DEL.
bool hasControlCharacter(const std::string& line) {
  for (const char ch : line) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\t') || c == 0x7F) return true;
  }
  return false;
}

PlyFormat parseFormat(std::istringstream& ls, const std::string& what) {
  std::string name, version;
  ls >> name >> version;
  if (name == "ascii") return PlyFormat::kAscii;
  if (name == "binary_little_endian") return PlyFormat::kBinaryLittleEndian;
  if (name == "binary_big_endian") return PlyFormat::kBinaryBigEndian;
  throw InputError(what + ": unsupported PLY format '" + name + "'");
}

PlyElement parseElement(std::istringstream& ls, const std::string& what) {
  PlyElement e;
  std::string count;
  ls >> e.name >> count;
  const auto r = std::from_chars(count.data(), count.data() + count.size(), e.count);
  if (e.name.empty() || count.empty() || r.ec != std::errc() || r.ptr != count.data() + count.size())
    throw InputError(what + ": malformed PLY element line (expected 'element NAME COUNT', COUNT >= 0)");
  return e;
}

PlyProperty parseProperty(std::istringstream& ls, const std::string& what) {
  PlyProperty p;
  ls >> p.type;
  if (p.type == "list") {
    p.list = true;
    ls >> p.countType >> p.type;
    if (plyTypeSize(p.countType) == 0) throw InputError(what + ": unknown PLY type '" + p.countType + "'");
  }
  ls >> p.name;
  if (plyTypeSize(p.type) == 0) throw InputError(what + ": unknown PLY type '" + p.type + "'");
  if (p.name.empty()) throw InputError(what + ": PLY property without a name");
  return p;
}

}  // namespace

int plyTypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

std::uint64_t minimumBytes(const PlyElement& e, PlyFormat format) {
  std::uint64_t record = 0;
  for (const PlyProperty& p : e.properties)
    record += format == PlyFormat::kAscii ? 2 : plyTypeSize(p.list ? p.countType : p.type);
  return saturatingMul(record, e.count);
}

PlyHeader readPlyHeader(std::istream& in, std::uint64_t fileBytes, const std::string& what) {
  std::string line;
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r"))
    throw InputError(what + ": not a PLY file");
  PlyHeader h;
  bool sawFormat = false, ended = false;
  std::size_t number = 1;
  while (!ended && std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // assimp 5.2 reads past an "end_header" followed by a control character and never returns.
    if (hasControlCharacter(line))
      throw InputError(what + ": control character in PLY header line " + std::to_string(number));
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "format") {
      h.format = parseFormat(ls, what);
      sawFormat = true;
    } else if (key == "element") {
      h.elements.push_back(parseElement(ls, what));
    } else if (key == "property") {
      if (h.elements.empty()) throw InputError(what + ": PLY property before any element");
      h.elements.back().properties.push_back(parseProperty(ls, what));
    } else if (key == "end_header") {
      ended = true;
    } else if (key != "comment" && key != "obj_info" && !key.empty()) {
      throw InputError(what + ": unknown PLY header line '" + line.substr(0, 40) + "'");
    }
  }
  if (!ended) throw InputError(what + ": PLY header without end_header (truncated?)");
  if (!sawFormat) throw InputError(what + ": PLY header without a format line");
  h.bytes = static_cast<std::uint64_t>(in.tellg());
  const std::uint64_t body = fileBytes > h.bytes ? fileBytes - h.bytes : 0;
  // The last ASCII value may lack its separator.
  const std::uint64_t room = body + (h.format == PlyFormat::kAscii ? 1 : 0);
  std::uint64_t need = 0;
  for (const PlyElement& e : h.elements) {
    if (e.count > 0 && e.properties.empty())
      throw InputError(what + ": PLY element '" + e.name + "' has records but no properties");
    need += minimumBytes(e, h.format);
    if (need > room || need < minimumBytes(e, h.format))
      throw InputError(what + ": the header claims " + std::to_string(e.count) + " " + e.name +
                       " records, more than the " + std::to_string(fileBytes) + "-byte file can hold");
  }
  return h;
}

std::uint64_t countDataLines(std::istream& in, const std::string& what) {
  std::uint64_t lines = 0;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (hasControlCharacter(line))
      throw InputError(what + ": control character (NUL, vertical tab, ...) in the ASCII PLY data");
    if (line.find_first_not_of(" \t") != std::string::npos) ++lines;
  }
  return lines;
}

}  // namespace csfa::io_internal
