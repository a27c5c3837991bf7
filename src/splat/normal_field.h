// The linear normal field of a Phong splat, fitted by least squares (Botsch et al. 2004, Eq. 3-4).
#pragma once

#include <glm/glm.hpp>

#include <cstddef>
#include <span>

namespace ps {

/// Result of the fit in the splat's frame (U, V, n_p): the unnormalized normal at parameters (u, v) is
/// N(u, v) = (x_bar + u * alpha) U + (y_bar + v * beta) V + n_p   (Eq. 2 in homogeneous form, Fig. 1).
struct LinearNormalField {
  double x_bar = 0.0, y_bar = 0.0;  ///< centre normal n_bar = x_bar U + y_bar V + n_p
  double alpha = 0.0, beta = 0.0;   ///< tilt along U per unit u, along V per unit v
  std::size_t used = 0;             ///< samples that entered the systems
  std::size_t rejected = 0;         ///< samples left out: normal too close to the plane (|n.n_p| < min_cos)
};

/// Fits the field to samples with Eq. 1 parameters `uv[i]` and normals `normals[i]`, both expressed in
/// the splat frame: normals[i] = (n.U, n.V, n.n_p) for a unit sample normal n (any orientation).
/// Each normal becomes the homogeneous point (x, y) = (n.U / n.n_p, n.V / n.n_p), so its sign cancels.
/// Samples with |n.n_p| < min_cos cannot be represented (the division blows up) and are left out.
/// The two 2x2 normal-equation systems (Eq. 3 and Eq. 4) are solved with the least-norm pseudo-inverse
/// when singular (fewer than two usable samples, or all at the same u or v), so the result is always
/// finite; with no usable sample it is the plane normal (all zeros).
LinearNormalField fit_linear_normal_field(std::span<const glm::dvec2> uv, std::span<const glm::dvec3> normals,
                                          double min_cos);

/// Least-norm solution of the symmetric 2x2 system [m00 m01; m01 m11] x = r (Moore-Penrose pseudo-inverse,
/// eigenvalues below 1e-12 of the largest treated as zero).
glm::dvec2 solve_sym2_least_norm(double m00, double m01, double m11, const glm::dvec2& r);

}  // namespace ps
