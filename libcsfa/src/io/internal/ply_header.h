#pragma once
// The header of a PLY file (ASCII, binary little or big endian), and the least number of bytes its body
// can take, so that a count a file claims is checked against the file's size before anything is
// allocated. One parser for the point-cloud reader and the mesh loader's checks.
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace csfa::io_internal {

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct PlyProperty {
  std::string name;
  std::string type;  // scalar type, or the item type of a list
  bool list = false;
  std::string countType;  // type of a list's length
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::uint64_t bytes = 0;  // length of the header including "end_header\n"
};

// Size in bytes of a PLY scalar type name (char/int8 ... double/float64); 0 for an unknown name.
int plyTypeSize(const std::string& type);

// Parses the header at the start of `in` and leaves `in` at the first body byte. `fileBytes` is the
// file's size: every element count is checked against it at once. Throws InputError("<what>: ...").
PlyHeader readPlyHeader(std::istream& in, std::uint64_t fileBytes, const std::string& what);

// Least body size of `element`'s records: ASCII, 2 bytes per value (a digit and a separator); binary,
// the scalar sizes, a list counting as its length field alone. Saturates at UINT64_MAX.
std::uint64_t minimumBytes(const PlyElement& element, PlyFormat format);

// Non-blank lines from `in`'s position to the end: in an ASCII PLY body, one per record. Throws
// InputError("<what>: ...") on a control character (tab and line ends aside).
std::uint64_t countDataLines(std::istream& in, const std::string& what);

}  // namespace csfa::io_internal
