// How well splats' normal fields match the sample normals: the measure behind the paper's claim that a
// linear field (Eq. 2) beats a constant normal per splat.
#pragma once

#include "geom/point_set.h"
#include "splat/splat_fit.h"

#include <cstddef>
#include <memory>
#include <vector>

namespace ps {

class KdTree;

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

/// For each sample, the splat it was fitted to as near as the splats tell: of those whose plane is within
/// `epsilon` and whose clipped ellipse contains it, the one with the nearest centre among those whose plane
/// normal is within `crease_angle_deg` of the sample's (the cover never grows a cluster across a crease),
/// else the one with the nearest centre. The normal errors are measured against that splat. `points` must
/// have normals (unoriented: angles are taken up to sign).
CutCoverage cut_coverage(const std::vector<Splat>& splats, const PointSet& points, double epsilon,
                         double crease_angle_deg = 40.0);

/// How far a set of splats reaches beyond the samples it stands for: the "other side" of the geometric
/// error, which bounds the samples' distance to the splats but not the splats' distance to the samples
/// (an ellipse enclosing a rectangular face, or a crease-free splat over a corner, overhangs the edge).
struct Overhang {
  double area = 0.0;          ///< total area of the splats (clipped ellipses), object units squared
  double area_beyond = 0.0;   ///< of which farther than `threshold` from every sample
  double max_distance = 0.0;  ///< largest distance of a splat point from the nearest sample
  double p99_distance = 0.0;  ///< 99th percentile of that distance, by area
  double gap = 0.0;           ///< 99th percentile of the samples' nearest-neighbour distance (sample_gap)
};

/// The samples, indexed once for measuring the overhang of several sets of splats (the levels of a store).
class OverhangMeter {
 public:
  /// `points` must not be empty and must outlive the meter. Builds a k-d tree and the samples' gap.
  explicit OverhangMeter(const PointSet& points);
  ~OverhangMeter();
  double gap() const { return gap_; }  ///< 99th percentile of the samples' nearest-neighbour distance
  /// Measures every splat at `rings` x 4*`rings` points spread evenly over its ellipse by area (those a
  /// clip line removes skipped), each the distance to the nearest sample, each weighted by its share of
  /// the splat's area. A point of the surface itself lies up to about the sample spacing from every
  /// sample, so a splat point counts as beyond when it is farther than `threshold` + gap(): pass all the
  /// samples.
  Overhang measure(const std::vector<Splat>& splats, double threshold, int rings = 6) const;

 private:
  std::unique_ptr<KdTree> tree_;
  double gap_ = 0.0;
};

/// OverhangMeter(points).measure(splats, threshold, rings); nothing (all zero) when there are no points,
/// no splats or no rings.
Overhang splat_overhang(const std::vector<Splat>& splats, const PointSet& points, double threshold, int rings = 6);

}  // namespace ps
