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

/// The same decomposition without iterating (about 3x faster), for the millions of small covariances of
/// normal estimation: eigenvalues from the characteristic cubic (Smith 1961), the eigenvector of the
/// better separated extreme eigenvalue from cross products of the rows of A - lambda I, the other two
/// by a 2x2 rotation in its orthogonal complement (after D. Eberly, "A Robust Eigensolver for 3x3
/// Symmetric Matrices", 2014), eigenvalues then taken as Rayleigh quotients of their vectors. Eigenvalues
/// are accurate to a few ulps of the largest one, like sym_eigen3's; the eigenvectors of well separated
/// eigenvalues to about 1e-15 / (relative gap) radians, so a plane's normal is exact where its
/// neighbourhood is not round in all three directions. Never NaN for finite input.
SymEigen3 sym_eigen3_closed_form(const glm::dmat3& a);

}  // namespace ps
