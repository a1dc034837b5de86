// libFuzzer target: the parser of a controller's answer in `csfa serve` (ServeSession::parseAnswer).
// Every input is either accepted (a reading or no data for the expected id) or refused with a message
// naming what is wrong; it never throws, and an accepted reading is finite with a unit normal.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "csfa/scan/serve_session.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);
  const csfa::ServeSession::Answer a = csfa::ServeSession::parseAnswer(line, 3);
  if (a.ok == !a.error.empty()) __builtin_trap();
  if (a.reading && (!a.reading->point.allFinite() || std::abs(a.reading->normal.norm() - 1.0) > 1e-6))
    __builtin_trap();
  return 0;
}
