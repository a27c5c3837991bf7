// In-core normal estimation for point sets that come without normals (e.g. LAS lidar scans):
// PCA over k nearest neighbours, optional crease sharpening, consistent orientation along a minimum
// spanning tree of the k-NN graph (Hoppe et al. 1992).
#pragma once

#include "geom/kdtree.h"
#include "geom/point_set.h"

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace ps {

/// How the sign of each estimated normal is chosen (PCA itself gives an unoriented line).
enum class NormalOrientation {
  /// Keep whatever sign the eigen-solver produced: arbitrary, but deterministic.
  none,
  /// Propagate along a minimum spanning tree of the symmetric k-NN graph, weights 1 - |n_i . n_j|.
  /// Each connected component without anchors (see NormalEstimation) is rooted at its sample
  /// farthest from the component's centroid, whose normal is made to point away from that centroid.
  /// Right for closed or nearly closed objects; on an open surface (terrain) the root's side is a
  /// guess, prefer `upward` or `toward_viewpoint` there.
  outward,
  /// As `outward`, but each unanchored component is rooted at its highest sample (largest z), whose
  /// normal is made to point to +z (Hoppe et al.'s choice).
  upward,
  /// No propagation: every estimated normal independently faces `NormalEstimation::viewpoint`
  /// (n . (viewpoint - p) >= 0). Right for a single scan taken from a known sensor position.
  toward_viewpoint,
};

/// Parameters of estimate_normals().
struct NormalEstimation {
  /// Neighbours for the PCA fit and for the orientation graph, the sample itself included. Must be >= 3;
  /// 10..30 suits clean scans, more for noisy ones (smoother, but creases smear over more samples).
  int k = 16;
  /// true: estimate only the samples whose normal is unknown (zero or non-finite) and keep the given
  /// normals bit for bit; false: re-estimate every sample.
  bool only_missing = true;
  /// Sharpen creases: a sample whose own neighbourhood fits a plane badly (it straddles a crease) takes
  /// the normal of the neighbour whose neighbourhood fits a plane well and passes through the sample.
  /// Costs about one extra pass over the neighbour lists.
  bool refine_creases = true;
  NormalOrientation orientation = NormalOrientation::outward;
  /// Sensor position for NormalOrientation::toward_viewpoint, same frame as the positions.
  glm::dvec3 viewpoint{0.0};
  /// Optional, for the propagating orientations: which side of the surface is outside, when known from
  /// elsewhere (the preprocessor's exterior grid, which sees the whole input while one chunk sees only
  /// its part). side(p, n) is +1 when n at sample p points out of the data, -1 when into it, 0 unknown.
  /// Each component of the graph without anchors is flipped as a whole when its samples vote -1 more
  /// often than +1; with no votes its root decides, as without this.
  std::function<int(const glm::dvec3& p, const glm::dvec3& n)> side;
};

/// What estimate_normals() did.
struct NormalEstimationStats {
  std::uint64_t estimated = 0;   ///< samples that received an estimated normal
  std::uint64_t flipped = 0;     ///< estimated normals the orientation step reversed (relative to the
                                 ///< eigen-solver's arbitrary sign; informational)
  std::uint64_t components = 0;  ///< connected components of the k-NN graph over the estimated samples
                                 ///< (0 unless the orientation propagates along a spanning tree)
  std::uint64_t anchored = 0;    ///< of those, components oriented from given normals instead of a root
  std::uint64_t sided = 0;       ///< of those, components whose sign NormalEstimation::side decided
  std::uint64_t side_flipped = 0;  ///< of those, components it reversed
  std::uint64_t unreliable = 0;  ///< degenerate neighbourhoods (coincident or collinear points): the
                                 ///< normal was borrowed from a neighbour, or is +z / the perpendicular
                                 ///< to the line nearest +z
};

/// Fills `points.normals` with a unit normal for every sample; `normals` is resized to size() first if
/// it is empty. Positions are read only.
///
/// Method: the k nearest neighbours of each sample (the sample included) are centred in double
/// precision; the eigenvector of the smallest eigenvalue of their covariance is the normal. Then
/// (optionally) creases are sharpened and the signs made consistent per `params.orientation`.
///
/// Anchors: with `only_missing` and some given normals, the propagating orientations start from the
/// given normals that are among the k nearest neighbours of an estimated sample; a component of the
/// graph touching no given normal falls back to its root. With `only_missing == false`, a sample whose
/// old normal was known gets the new normal's sign that agrees with the old one, and propagation starts
/// there. Given normals need not be consistent with each other; each estimated normal follows the
/// anchor its spanning tree grew from.
///
/// Guarantees: no NaN; every written normal has unit length (float rounding aside); the result does
/// not depend on the number of threads (the k-NN/PCA passes run in parallel with TBB, the orientation
/// is sequential). Runs in O(n k log n) time; peak extra memory about 4k + 150 bytes per sample
/// (measured: 215 MB for a million samples at k = 16).
///
/// Preconditions (std::invalid_argument otherwise): params.k >= 3; `normals` empty or of size(); fewer
/// than 2^32 - 1 samples. Positions must be finite.
///
/// `tree`, when given, is a k-d tree built on `points.positions` (a caller that needs one anyway shares
/// it): no tree is built and the samples are visited in their given order instead of Morton order, so
/// give them in a spatially coherent order (the k-NN queries are ~3x slower on shuffled input).
NormalEstimationStats estimate_normals(PointSet& points, const NormalEstimation& params, const KdTree* tree = nullptr);

/// The same on bare arrays: `normals` (empty or one per position) is filled as PointSet::normals above.
///
/// `neighbor_lists`, when given with `tree`: on return, min(k, size) entries per position, nearest first
/// (the position itself among them), indices into `positions`, for every estimated sample, and rows of
/// 0xffffffff for the others (empty when none was estimated): the k-NN lists the estimate used, for a
/// caller that needs them again (a store chunk's covers).
NormalEstimationStats estimate_normals(const std::vector<glm::dvec3>& positions, std::vector<glm::vec3>& normals,
                                       const NormalEstimation& params, const KdTree* tree = nullptr,
                                       std::vector<std::uint32_t>* neighbor_lists = nullptr);

}  // namespace ps

namespace ps::detail {

/// Internal to normal estimation (shared by normal_estimation.cpp and normal_orientation.cpp).
/// The k-NN graph over the estimated samples; every reference outlives the call that uses it.
struct NormalGraph {
  static constexpr std::uint32_t kNone = 0xffffffffu;
  const std::vector<glm::dvec3>& positions;     ///< all samples
  const std::vector<glm::vec3>& given;          ///< all samples' normals before estimation, or empty
  const std::vector<std::uint32_t>& samples;    ///< estimated samples, as indices into positions
  const std::vector<std::uint32_t>& local;      ///< index into positions -> index into samples, or kNone
  const std::vector<std::uint32_t>& neighbors;  ///< `m` per estimated sample, indices into positions
  const std::vector<double>& reach;             ///< per estimated sample: squared distance of its m-th
                                                ///< (farthest) neighbour
  std::size_t m;
};

/// Flips `normals` (one unit normal per estimated sample) to a consistent orientation along minimum
/// spanning trees (mode outward or upward); fills stats.flipped, components and anchored.
void orient_along_spanning_tree(const NormalGraph& graph, NormalOrientation mode, std::vector<glm::dvec3>& normals,
                                NormalEstimationStats& stats,
                                const std::function<int(const glm::dvec3&, const glm::dvec3&)>& side = {});

}  // namespace ps::detail
