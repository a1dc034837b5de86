#pragma once
// Tangent frame of Section 2: for a unit normal n take the standard basis vector e_i with the smallest
// |n_i| (first index on ties), Gram-Schmidt it against n to get x, then y = n x x. The four flood-fill
// directions are +x, -x, +y, -y.
#include <Eigen/Core>

namespace csfa {

struct TangentFrame {
  Eigen::Vector3d x;  // unit, orthogonal to n
  Eigen::Vector3d y;  // unit, y = n x x
};

// `normal` need not be unit; it must be non-zero and finite.
TangentFrame tangentFrame(const Eigen::Vector3d& normal);

}  // namespace csfa
