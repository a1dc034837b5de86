#pragma once
// A coordinate moved by one representable step, where leaf-key arithmetic in float and double is
// most likely to round the other way: 0 / 1 one float step up / down, 2 / 3 one double step up /
// down, anything else unchanged.
#include <cmath>
#include <limits>

namespace csfa::test {

inline double oneStepAside(double c, int how) {
  switch (how) {
    case 0:
      return std::nextafter(static_cast<float>(c), std::numeric_limits<float>::infinity());
    case 1:
      return std::nextafter(static_cast<float>(c), -std::numeric_limits<float>::infinity());
    case 2:
      return std::nextafter(c, 1e300);
    case 3:
      return std::nextafter(c, -1e300);
    default:
      return c;
  }
}

}  // namespace csfa::test
