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
  double spacing = 0.0;      ///< median distance from a probe to its nearest sample elsewhere (duplicates skipped)
  /// Median angle (degrees, orientation ignored) between a probe's normal and the normal of the plane
  /// through its k nearest samples; 0 when the set has no normals. The normals' own noise, as the crease
  /// test sees it.
  double normal_noise_deg = 0.0;
  /// Median over the probes of the median angle (degrees, orientation ignored) between a probe's normal and
  /// the normals of its 8 nearest other samples (the given normals, or each one's k-NN plane normal when the
  /// set has none): what the crease test compares with its angle. normal_noise_deg reads 0 for normals
  /// estimated from those same planes; this does not. Curvature and noise both raise it; creases, a 1-D
  /// set among the 2-D surface, leave the median alone.
  double neighbor_angle_deg = 0.0;
  std::size_t probes = 0;    ///< samples probed (spread evenly through the set)
};

/// Probes at most `max_probes` samples (every n-th), with `k` neighbours each (all samples when fewer).
/// Fewer than 2 samples, or all at one position, give a spacing of 0.
SurfaceScale measure_surface_scale(const PointSet& points, int k = 16, std::size_t max_probes = 20000);

/// The tolerance that models the surface but not its noise: 3 x noise (samples of a Gaussian spread lie
/// within 3 sigma of their plane, 99.7%), and at least a tenth of the spacing (on clean data the tolerance
/// then follows the sampling density rather than a fixed fraction of the extent). Measured on the
/// generated terrain with 2 cm noise (docs/PERFORMANCE.md): below 3 sigma the shading against the clean
/// surface gets worse while the splats multiply, above it too; a floor of half the spacing (the first
/// version) sat at 3.5 x that optimum there.
double auto_epsilon(const SurfaceScale& scale);

/// The crease angle that tells sharp features from noisy normals: 6 x neighbor_angle_deg, at least
/// `floor_deg` (40, the default crease angle) and at most 90 (orientation-free angles never exceed it: no
/// creases at all). A splat's neighbourhood holds hundreds of graph edges, so the noise must pass the
/// crease angle on well under one edge in a thousand. For Gaussian normal errors the 99.9th percentile of
/// the neighbour angle is 2.2 x its median (Rayleigh), but normals estimated from noisy positions have a
/// heavier tail: on a unit sphere sampled 30k times with radial noise of 0.002, 0.005 and 0.012 (0.2, 0.5
/// and 1.2 x the noise-free nearest-neighbour spacing), k = 16 PCA normals, the 99.9th percentile was 4.0,
/// 4.5 and 6.7 x the median.
/// Creases, a 1-D set among the 2-D surface, leave the median alone, so clean data with sharp features
/// (median a few degrees: fandisk 0.05, armadillo 5.5) keeps the floor.
double auto_crease_angle(const SurfaceScale& scale, double floor_deg = 40.0);

}  // namespace ps
