// How finely a point set resolves its surface, measured from the samples alone (issue 11: "model only what
// the data holds"): the noise of the samples about their local planes and the sample spacing, from which
// `fit --epsilon auto` picks its tolerance.
#pragma once

#include "geom/point_set.h"

#include <cstddef>

namespace ps {

struct SurfaceScale {
  /// Median over the probes of the RMS distance of a probe's k nearest samples from their least-squares
  /// plane, corrected for the 3 degrees of freedom the plane takes (sqrt(k / (k - 3))). Gaussian noise of
  /// standard deviation sigma along the normal reads as sigma; on a clean surface it reads as the
  /// curvature's sagitta over the neighbourhood, about kappa r^2 / 4 for radius r.
  double noise = 0.0;
  double spacing = 0.0;      ///< median distance from a probe to its nearest other sample
  /// Median angle (degrees, orientation ignored) between a probe's normal and the normal of the plane
  /// through its k nearest samples; 0 when the set has no normals. The normals' own noise, as the crease
  /// test sees it.
  double normal_noise_deg = 0.0;
  std::size_t probes = 0;    ///< samples probed (spread evenly through the set)
};

/// Probes at most `max_probes` samples (every n-th), with `k` neighbours each. Empty or tiny sets give zeros.
SurfaceScale measure_surface_scale(const PointSet& points, int k = 16, std::size_t max_probes = 20000);

/// The tolerance that models the surface but not its noise: 3 x noise (samples of a Gaussian spread lie
/// within 3 sigma of their plane, 99.7%), and at least a tenth of the spacing (on clean data the tolerance
/// then follows the sampling density rather than a fixed fraction of the extent). Measured on the
/// generated terrain with 2 cm noise (docs/PERFORMANCE.md): below 3 sigma the shading against the clean
/// surface gets worse while the splats multiply, above it too; a floor of half the spacing (the first
/// version) sat at 3.5 x that optimum there.
double auto_epsilon(const SurfaceScale& scale);

}  // namespace ps
