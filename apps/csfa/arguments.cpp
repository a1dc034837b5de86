#include "arguments.h"

#include <cstdio>
#include <string_view>

namespace csfa::cli {

namespace {

// Offset of the first byte that breaks UTF-8 (overlong forms, surrogates and code points past U+10FFFF
// included, as JSON writers reject them), or npos.
std::size_t firstInvalidUtf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    int extra = 0;
    unsigned lo = 0x80, hi = 0xBF;  // range of the second byte
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      extra = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      extra = 2;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      extra = 3;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return i;
    }
    if (i + extra >= s.size()) return i;  // truncated sequence
    for (int k = 1; k <= extra; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xBF)) return i;
    }
    i += extra + 1;
  }
  return std::string_view::npos;
}

}  // namespace

std::optional<std::string> invalidUtf8Argument(const std::vector<std::string>& args) {
  for (std::size_t a = 1; a < args.size(); ++a) {
    const std::size_t at = firstInvalidUtf8(args[a]);
    if (at == std::string_view::npos) continue;
    const std::string& prev = args[a - 1];
    const bool value = a > 1 && prev.rfind("--", 0) == 0 && args[a].rfind("--", 0) != 0;
    std::string where = value ? prev : "argument " + std::to_string(a);
    if (const auto eq = args[a].find('='); args[a].rfind("--", 0) == 0 && eq != std::string::npos && eq < at)
      where = args[a].substr(0, eq);
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(args[a][at]));
    return where + ": not valid UTF-8 (byte " + byte + " at offset " + std::to_string(at) +
           "); csfa needs UTF-8 paths and options";
  }
  return std::nullopt;
}

}  // namespace csfa::cli
