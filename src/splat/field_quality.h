// How well splats' normal fields match the sample normals: the measure behind the paper's claim that a
// linear field (Eq. 2) beats a constant normal per splat.
#pragma once

#include "geom/point_set.h"
#include "splat/splat_fit.h"

#include <cstddef>
#include <vector>

namespace ps {

/// RMS angles in radians, over all samples of all clusters, measured at the samples.
struct FieldErrors {
  double linear = 0.0;    ///< the fitted linear normal field (Eq. 2)
  double constant = 0.0;  ///< the same splats' constant centre normal n-bar
  std::size_t clusters = 0, samples = 0;
};

/// Fits one splat to each cluster of the `cluster_size` nearest samples around every `stride`-th sample
/// (fit_splat with default options) and compares both normal models with the samples' own normals.
/// `points` must have normals.
FieldErrors knn_cluster_field_errors(const PointSet& points, std::size_t cluster_size, std::size_t stride);

/// How a set of splats (one level of a store, say) covers samples with known normals.
struct CutCoverage {
  std::size_t samples = 0;
  std::size_t uncovered = 0;  ///< samples farther than `epsilon` from every splat's plane, or outside its ellipse
  double rms_linear = 0.0;    ///< radians, over covered samples: the covering splat's linear field (Eq. 2)
  double rms_constant = 0.0;  ///< radians: the same splat's constant normal
};

/// For each sample, the splat it lies on: of those whose clipped ellipse contains it, the one whose plane
/// is nearest, if within `epsilon`. The normal errors are measured against that splat. `points` must have
/// normals (unoriented: angles are taken up to sign).
CutCoverage cut_coverage(const std::vector<Splat>& splats, const PointSet& points, double epsilon);

}  // namespace ps
