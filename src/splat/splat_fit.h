// Fitting one Phong splat to a cluster of samples (Botsch, Spernat, Kobbelt 2004, Sec. 3).
#pragma once

#include "splat/splat.h"

#include <glm/glm.hpp>

#include <cstddef>
#include <span>

namespace ps {

struct FitOptions {
  /// Samples whose normal makes |n.n_p| < min_normal_cos with the plane normal are left out of the
  /// normal field (the homogeneous representation divides by n.n_p); 0.1 is about 84 degrees.
  double min_normal_cos = 0.1;
  /// The principal-curvature frame (eigenvectors of the least-squares shape operator, see splat_fit.cpp)
  /// is used when its two curvatures differ by at least this fraction of the larger magnitude; otherwise
  /// (umbilic or flat clusters) the plane's own PCA axes are used.
  double curvature_anisotropy = 0.05;
  /// Lower bound on both radii, in object units (>= 0). Keeps 1- and 2-sample clusters visible.
  double min_radius = 0.0;
  /// Added to both radii after the enclosing ellipse is found, in object units (>= 0): the overlap that
  /// closes the gaps between neighbouring splats (see cover.h).
  double margin = 0.0;
};

/// Diagnostics of one fit.
struct SplatFit {
  Splat splat;
  double max_plane_distance = 0.0;  ///< max |distance| of the cluster's samples from the splat plane
  std::size_t normals_used = 0;     ///< samples that entered Eq. 3-4
  std::size_t normals_rejected = 0; ///< samples with normals too close to the plane (see FitOptions)
  bool curvature_frame = false;     ///< tangent axes from the normal covariance (else plane PCA axes)
};

/// Fits a splat to `positions` (at least one) with optional `normals` (empty, or one per position; a zero
/// normal means unknown and is ignored). Steps, all in double precision on samples centred first:
///  1. least-squares plane through the centroid (smallest eigenvector of the position covariance); for
///     coincident or collinear samples the plane comes from the sample normals instead;
///  2. plane normal n_p oriented to agree with the majority of the sample normals;
///  3. tangent axes U, V: the principal curvature directions of the sample normals' field when well
///     defined (the paper's sum n_i n_i^T estimate, generalized so that |k1| = |k2| works), else the
///     plane's PCA axes;
///  4. minimum-area enclosing ellipse of the projected samples with those axes (its centre is the splat
///     centre c), radii floored at min_radius, then grown by margin;
///  5. linear normal field by Eq. 3-4 (normal_field.h), stored as unit n_bar with alpha, beta rescaled.
/// The result is finite for any finite input (translation by 1e7 or scaling by 1e-6..1e6 included) and
/// independent of the samples' order. Colour and clip lines are left at their defaults.
SplatFit fit_splat(std::span<const glm::dvec3> positions, std::span<const glm::vec3> normals,
                   const FitOptions& options = {});

/// RMS angle in radians between the splat's normal field (Eq. 2, or its constant centre normal when
/// `constant` is true) and the sample normals, measured at the samples' own (u, v). Normals are compared
/// up to sign (the fit is orientation-invariant); zero normals are skipped.
double normal_field_rms_angle(const Splat& splat, std::span<const glm::dvec3> positions,
                              std::span<const glm::vec3> normals, bool constant);

}  // namespace ps
