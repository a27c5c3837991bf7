// Eigen-decomposition of symmetric 3x3 matrices (cyclic Jacobi), double precision.
#pragma once

#include <glm/glm.hpp>

namespace ps {

/// Eigenvalues in descending order and the matching unit eigenvectors (an orthonormal, right-handed frame).
struct SymEigen3 {
  glm::dvec3 values;      ///< values[0] >= values[1] >= values[2]
  glm::dmat3 vectors;     ///< vectors[i] (a column) belongs to values[i]
};

/// Decomposes the symmetric matrix `a` (only its symmetric part is read). Accurate to a few ulps of the
/// largest eigenvalue; never produces NaN for finite input. A zero matrix gives the identity frame.
SymEigen3 sym_eigen3(const glm::dmat3& a);

}  // namespace ps
