// Splat generation for a whole point set: a cover of every sample by Phong splats within a tolerance.
#pragma once

#include "geom/kdtree.h"
#include "geom/neighbor_graph.h"
#include "geom/point_set.h"
#include "splat/splat.h"
#include "splat/splat_fit.h"

#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

namespace ps {

struct CoverParams {
  /// Tolerance in object units: every sample ends up within epsilon of some splat's plane and inside its
  /// ellipse (the covering criterion of Botsch et al. 2004 Sec. 3 / Wu & Kobbelt 2004).
  double epsilon = 0.0;
  /// Neighbouring samples whose normals differ by more than this (up to sign) are on two sides of a
  /// sharp feature: clusters do not grow across it and splats get clip lines there instead.
  double crease_angle_deg = 40.0;
  /// Upper bound on a cluster's radius around its seed, object units; 0 = none.
  double max_radius = 0.0;
  /// Neighbours per sample in the graph the clusters grow over.
  int neighbors = 8;
  /// Each splat's radii grow by margin_factor times the mean distance of its samples to their k-th
  /// neighbour: about the covering radius of the samples, so that neighbouring splats overlap instead of
  /// leaving the gaps between samples open (0.5 * d_8 = h / sqrt(2) on a square grid of spacing h).
  double margin_factor = 0.5;
  /// Growth stops once the cluster centroid sits farther than this fraction of the cluster radius from
  /// its seed (in the plane): the disk has run into a boundary of the data, and a truncated disk's
  /// enclosing ellipse would overhang it.
  double balance = 0.25;
  FitOptions fit;  ///< min_normal_cos and curvature_anisotropy; margin and min_radius are set per splat
  /// When not 0, the cover stops once it holds this many splats with samples still uncovered
  /// (CoverStats::stopped): for callers that discard covers of that size (a store node's refits keep
  /// the smallest). The splats made until then are the same as without the limit.
  std::size_t max_splats = 0;
};

struct CoverStats {
  std::size_t samples = 0;
  std::size_t splats = 0;
  std::size_t clipped_splats = 0;   ///< splats with at least one clip line
  std::size_t clip_lines = 0;
  std::size_t boundary_clip_lines = 0;  ///< of clip_lines, those at boundaries of the data (not creases)
  std::size_t single_sample_splats = 0;
  double mean_cluster_size = 0.0;   ///< samples per cluster the splats were fitted to
  bool stopped = false;  ///< CoverParams::max_splats reached before every sample was covered
};

struct Cover {
  std::vector<Splat> splats;
  CoverStats stats;
};

/// A unit normal in 32 bits for CoverContext: the octahedral map (Cigolle et al. 2014), 16 bits a
/// coordinate (within 0.005 degrees); (0, 0, 0) and non-finite normals pack to kUnknownNormal.
constexpr std::uint32_t kUnknownNormal = 0xffffffffu;
std::uint32_t pack_normal(const glm::vec3& n);
/// The unit normal pack_normal stands for; (0, 0, 0) for kUnknownNormal.
glm::dvec3 unpack_normal(std::uint32_t packed);

/// Samples around the set being covered that it need not cover (in a store build: the rest of the chunk
/// and its halo, around one node's samples): where they continue the surface past the set's own samples,
/// the footprint is not at an edge of the data and gets no boundary clip line there. A node's border is
/// not an edge of the surface: clipping there left seams of clip lines and pinholes along every node face.
/// Same frame as the points; the tree indexes `positions` (both must outlive the call).
struct CoverContext {
  const std::vector<glm::dvec3>* positions = nullptr;
  const KdTree* tree = nullptr;
  /// Optional: `list_k` nearest of `positions` per position (nearest first, itself among them; rows of
  /// 0xffffffff where unknown), e.g. normal estimation's k-NN lists. A set that is a contiguous range of
  /// `positions` borrows its neighbour graph from them (CoverIndex's shared form).
  const std::vector<std::uint32_t>* lists = nullptr;
  int list_k = 0;
  /// Optional: a normal per position, packed (pack_normal; kUnknownNormal where unknown). Then samples of
  /// the context outside the set's bounding box that lie under a splat's footprint with a normal beyond
  /// the crease angle from its plane (and agreeing with a quarter of their neighbours, from `lists` where
  /// a row is known, as the set's own witnesses must) witness a crease too: where a crease runs along or
  /// just past the set's border, its other side is only in the context, and without them the splats
  /// reached over it unclipped.
  const std::vector<std::uint32_t>* normals = nullptr;
  /// Optional: a sparser sample of the context (positions, their k-d tree, packed normals) where crease
  /// witnesses are looked up instead, for sets whose splats span many of the context's samples (a store
  /// node above the leaves); agreement is then judged by the `neighbors` nearest in it.
  const std::vector<glm::dvec3>* witness_positions = nullptr;
  const KdTree* witness_tree = nullptr;
  const std::vector<std::uint32_t>* witness_normals = nullptr;
};

/// The neighbour structures of a point set that a cover grows over (its k-d tree and k-nearest-neighbour
/// graph), built once and shared by covers of the same points at several tolerances (a store node's
/// refits: up to five covers of one set of representatives). `positions` must outlive it, unchanged.
class CoverIndex {
 public:
  /// Its own k-d tree over `positions` and the graph from it.
  CoverIndex(const std::vector<glm::dvec3>& positions, int neighbors);
  /// Borrowed: `positions` are (*context.positions)[first, first + positions.size()), in that order, and
  /// context.tree indexes context.positions. The graph comes from context.lists where a sample's list
  /// holds `neighbors` others of the range (then they are its `neighbors` nearest in the range), else from
  /// k-NN searches of context.tree widened until they do; radius queries search context.tree and keep the
  /// range. No tree is built. The same graph and query results as the first form, up to the order of
  /// neighbours at exactly equal distances.
  CoverIndex(const std::vector<glm::dvec3>& positions, int neighbors, const CoverContext& context, std::size_t first);
  const std::vector<glm::dvec3>* positions() const { return positions_; }
  const NeighborGraph& graph() const { return graph_; }
  /// The positions within `radius` of `query` (inclusive), as indices into positions(), in no particular
  /// (but deterministic) order. `out` is overwritten.
  /// `all`, when given and the index borrows (second form): the same search's hits among the whole
  /// context, as indices into context.positions (the set's own among them).
  void radius(const glm::dvec3& query, double radius, std::vector<Neighbor>& out,
              std::vector<Neighbor>* all = nullptr) const;
  /// Whether this is the borrowed form over `tree`; then positions() are its range from first().
  bool borrows(const KdTree* tree) const { return !own_ && tree_ == tree; }
  std::size_t first() const { return first_; }

 private:
  const std::vector<glm::dvec3>* positions_;
  std::optional<KdTree> own_;
  const KdTree* tree_;     // own_, or the context's
  std::size_t first_ = 0;  // the range within the tree's positions (the whole of them for own_)
  NeighborGraph graph_;
};

/// Greedy region-growing cover. Seeds are taken in Morton order among the samples not yet covered; each
/// grows a disk over the k-nearest-neighbour graph (nearest to the seed first, never across a crease edge)
/// while the least-squares plane of the disk's samples stays within epsilon of all of them and faces the way
/// they do (their sign-aligned mean normal within the crease angle of its own), and the disk is not
/// truncated by a boundary. The disk's samples
/// get one splat (fit_splat), clipped where samples across a crease edge show the other side's plane, and
/// with the clip lines left free, where the ellipse reaches over a boundary of the data (the line sits a
/// margin outside the last samples near its plane, the set's own and the `context`'s: where those run on
/// to the rim there is no line, and where the context's end, at a crease just past the set or at the edge
/// of what the context holds, the line stands there).
/// Splats may overlap (the samples of neighbouring clusters are shared, as in the paper).
/// `points.normals` may be empty (flat splats, no creases) or hold zero (unknown) normals; colours are
/// averaged per cluster when present. Deterministic. `progress(done, total)` is called now and then.
/// `index`, when given, must have been built on `points.positions` with `params.neighbors` (else
/// std::invalid_argument); the result is the same with or without it.
Cover cover_point_set(const PointSet& points, const CoverParams& params,
                      const std::function<void(std::size_t, std::size_t)>& progress = {},
                      const CoverContext& context = {}, const CoverIndex* index = nullptr);

}  // namespace ps
