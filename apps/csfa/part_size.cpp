#include "part_size.h"

#include <sstream>

#include "csfa/error.h"

namespace csfa::cli {

void checkPartSize(const TriangleMesh& mesh, double step, const std::string& what,
                   const std::string& scaleHint) {
  const Aabb box = boundingBox(mesh);
  const double across = (box.max - box.min).norm();
  if (!(across < step)) return;
  std::ostringstream s;
  s << what << ": the part is " << across << " mm across (its box's diagonal), less than one step (" << step
    << " mm)";
  if (!scaleHint.empty()) s << ": is it in another unit? " << scaleHint;
  throw InputError(s.str());
}

}  // namespace csfa::cli
