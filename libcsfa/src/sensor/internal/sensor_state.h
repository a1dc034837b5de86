#pragma once
// Private machinery of Sensor::saveState() / restoreState(): a flat byte string of tagged fields in
// host byte order (a checkpoint is resumed by the same build on the same machine). Doubles are stored
// as their 8 bytes, so a restored value is the same bits; a 64-bit Mersenne twister as its standard
// text form (operator<<), which restores the exact stream position.
#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <string_view>

#include "csfa/error.h"

namespace csfa::internal {

class StateWriter {
 public:
  void tag(std::string_view name) { bytes(std::string(name)); }
  void u64(std::uint64_t v) { out_.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void f64(double v) { out_.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void bytes(const std::string& s) {
    u64(s.size());
    out_ += s;
  }
  void rng(const std::mt19937_64& r) {
    std::ostringstream text;
    text << r;
    bytes(text.str());
  }
  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

// Every read throws InputError("sensor state: ...") when the bytes end early or a tag differs (a
// state saved by another kind of sensor).
class StateReader {
 public:
  explicit StateReader(std::string_view in) : in_(in) {}
  void tag(std::string_view name) {
    const std::string got = bytes();
    if (got != name)
      throw InputError("sensor state: saved by a '" + got + "' sensor, restored into a '" +
                       std::string(name) + "' one");
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    std::memcpy(&v, take(sizeof v).data(), sizeof v);
    return v;
  }
  double f64() {
    double v = 0.0;
    std::memcpy(&v, take(sizeof v).data(), sizeof v);
    return v;
  }
  std::string bytes() {
    const std::uint64_t n = u64();
    if (n > in_.size()) fail();
    return std::string(take(static_cast<std::size_t>(n)));
  }
  void rng(std::mt19937_64& r) {
    std::istringstream text(bytes());
    text >> r;
    if (text.fail()) throw InputError("sensor state: unreadable random stream");
  }
  // The state must end here.
  void finish() const {
    if (!in_.empty()) throw InputError("sensor state: " + std::to_string(in_.size()) + " bytes left over");
  }

 private:
  [[noreturn]] static void fail() { throw InputError("sensor state: truncated"); }
  std::string_view take(std::size_t n) {
    if (n > in_.size()) fail();
    const std::string_view out = in_.substr(0, n);
    in_.remove_prefix(n);
    return out;
  }
  std::string_view in_;
};

}  // namespace csfa::internal
