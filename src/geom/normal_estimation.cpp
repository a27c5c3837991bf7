// Normal estimation after H. Hoppe, T. DeRose, T. Duchamp, J. McDonald, W. Stuetzle, "Surface
// reconstruction from unorganized points", SIGGRAPH 1992, Sec. 3.2-3.3: the tangent plane of a sample is
// the least-squares plane of its k nearest neighbours (PCA: the eigenvector of the smallest eigenvalue
// of their covariance), and the signs are made consistent by propagation along a minimum spanning tree
// of the k-NN graph with weights 1 - |n_i . n_j| (normal_orientation.cpp).
//
// Crease sharpening (an addition, not in Hoppe et al.): a neighbourhood that straddles a crease fits a
// plane badly, so its PCA normal is a blend of the two sides. Such a sample instead takes the normal of
// the neighbour j minimising rms_j + |n_j . (p - c_j)| (j's plane fits j's neighbourhood well and passes
// through the sample), when that score beats the sample's own by a wide margin. Orientation is still
// propagated over the unsharpened normals, which turn smoothly around creases; a sharpened normal then
// takes the sign that agrees with its own sample's oriented PCA normal.
//
// Internally the samples are visited in Morton (Z-curve) order, so that neighbours in space are mostly
// neighbours in memory: that makes the k-NN queries about 3x faster on unordered input.
//
// Parallel passes only write their own sample's slots and read the previous pass's results, so the
// output does not depend on the number of threads.
#include "geom/normal_estimation.h"

#include "geom/morton.h"

#include "geom/kdtree.h"
#include "geom/sym_eigen3.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <limits>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

namespace ps {
namespace {

constexpr std::uint32_t kNone = detail::NormalGraph::kNone;

/// A sharpened normal replaces the sample's own only when its score is below this fraction of the
/// sample's own score: on smooth surfaces the scores are close and the sample keeps its own normal.
constexpr double kSharpenMargin = 0.25;

enum class Fit : std::uint8_t { plane, collinear, coincident };

bool is_known(const glm::vec3& n) {
  const float len2 = glm::dot(n, n);
  return len2 > 0.0f && std::isfinite(len2);
}

template <class Body>
void parallel_over(std::size_t count, const Body& body) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 256),
                    [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

/// The unit vector perpendicular to the unit `dir` closest to `ref` (any unit vector).
glm::dvec3 perpendicular_towards(const glm::dvec3& dir, const glm::dvec3& ref) {
  glm::dvec3 v = ref - glm::dot(ref, dir) * dir;
  if (glm::dot(v, v) < 1e-6) {  // ref along the line: use the axis least aligned with it
    const glm::dvec3 a = glm::abs(dir);
    const glm::dvec3 axis = a.x <= a.y && a.x <= a.z ? glm::dvec3(1, 0, 0)
                            : a.y <= a.z             ? glm::dvec3(0, 1, 0)
                                                     : glm::dvec3(0, 0, 1);
    v = axis - glm::dot(axis, dir) * dir;
  }
  return glm::normalize(v);
}

/// Per estimated sample: the PCA fit of its neighbourhood.
struct Fits {
  std::vector<std::uint32_t> neighbors;  // m per sample, nearest first, indices into positions
  std::vector<glm::dvec3> centroid_offset;  // the neighbourhood's centroid less the sample (exact when far out)
  std::vector<glm::dvec3> normal;  // unit; for a collinear fit the line's direction until resolved
  std::vector<double> rms;         // RMS distance of the neighbours to the fitted plane
  std::vector<double> reach;       // squared distance of the farthest neighbour
  std::vector<Fit> fit;
};

void fit_planes(const std::vector<glm::dvec3>& positions, const KdTree& tree, const std::vector<std::uint32_t>& samples,
                std::size_t m, Fits& f) {
  const std::size_t count = samples.size();
  f.neighbors.resize(count * m);
  f.centroid_offset.resize(count);
  f.normal.resize(count);
  f.rms.resize(count);
  f.reach.resize(count);
  f.fit.resize(count);
  parallel_over(count, [&](std::size_t begin, std::size_t end) {
    std::vector<Neighbor> found;
    for (std::size_t a = begin; a < end; ++a) {
      const std::uint32_t s = samples[a];
      const glm::dvec3 p = positions[s];
      // Samples in Morton order: the previous one is near, and its farthest neighbour bounds the search.
      if (a > begin && found.size() == m)
        tree.knn(p, m, found, knn_bound(p, positions[samples[a - 1]], found.back().distance_sq));
      else
        tree.knn(p, m, found);
      std::uint32_t* row = &f.neighbors[a * m];
      for (std::size_t j = 0; j < m; ++j) row[j] = j < found.size() ? found[j].index : s;
      f.reach[a] = found.back().distance_sq;

      // Centred on the sample first, so that large coordinates (scans at 1e6 m) lose no precision.
      glm::dvec3 mean(0.0);
      for (const Neighbor& q : found) mean += positions[q.index] - p;
      const double inv = 1.0 / double(found.size());
      mean *= inv;
      glm::dmat3 cov(0.0);
      for (const Neighbor& q : found) {
        const glm::dvec3 d = positions[q.index] - p - mean;
        cov += glm::outerProduct(d, d);
      }
      cov *= inv;
      const SymEigen3 e = sym_eigen3_closed_form(cov);
      // Coincident: the neighbourhood spreads over no more than the rounding of its coordinates (16 ulps).
      // (1e-13 of them once: a 20 um object 1e7 units out, its spacing 1e-13 of its coordinates, had every
      // neighbourhood called coincident.)
      const double scale = 16.0 * std::numeric_limits<double>::epsilon() *
                           std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
      f.centroid_offset[a] = mean;
      f.rms[a] = std::sqrt(std::max(e.values[2], 0.0));
      if (!(e.values[0] > scale * scale)) {
        f.fit[a] = Fit::coincident;
        f.normal[a] = glm::dvec3(0, 0, 1);
      } else if (!(e.values[1] > 1e-10 * e.values[0])) {
        f.fit[a] = Fit::collinear;
        f.normal[a] = e.vectors[0];
      } else {
        f.fit[a] = Fit::plane;
        f.normal[a] = e.vectors[2];
      }
    }
  });
}

/// Degenerate fits borrow the normal of their nearest neighbour with a plane fit or a given normal
/// (a collinear one keeps only the part perpendicular to its line), else +z.
void resolve_degenerate(const detail::NormalGraph& g, Fits& f) {
  const std::size_t m = g.m;
  parallel_over(g.samples.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t a = begin; a < end; ++a) {
      if (f.fit[a] == Fit::plane) continue;
      glm::dvec3 ref(0, 0, 1);
      for (std::size_t j = 0; j < m; ++j) {
        const std::uint32_t q = f.neighbors[a * m + j];
        const std::uint32_t b = g.local[q];
        if (b == kNone) {  // not estimated, so it has a given normal
          ref = glm::normalize(glm::dvec3(g.given[q]));
          break;
        }
        if (f.fit[b] == Fit::plane) {
          ref = f.normal[b];
          break;
        }
      }
      f.normal[a] = f.fit[a] == Fit::collinear ? perpendicular_towards(f.normal[a], ref) : ref;
    }
  });
}

/// For each sample, the sample (index into `samples`) whose normal it takes: itself unless sharpened.
std::vector<std::uint32_t> sharpen(const detail::NormalGraph& g, const Fits& f, bool enabled) {
  const std::size_t m = g.m;
  std::vector<std::uint32_t> donor(g.samples.size());
  parallel_over(g.samples.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t a = begin; a < end; ++a) {
      donor[a] = std::uint32_t(a);
      if (!enabled || f.fit[a] != Fit::plane) continue;
      const glm::dvec3 p = g.positions[g.samples[a]];
      // Distances to the planes through the centroids, from differences of nearby samples (exact far out).
      double best = kSharpenMargin * (f.rms[a] + std::abs(glm::dot(f.normal[a], -f.centroid_offset[a])));
      for (std::size_t j = 0; j < m; ++j) {
        const std::uint32_t b = g.local[f.neighbors[a * m + j]];
        if (b == kNone || b == a || f.fit[b] != Fit::plane) continue;
        const glm::dvec3 from_centroid = (p - g.positions[g.samples[b]]) - f.centroid_offset[b];
        const double score = f.rms[b] + std::abs(glm::dot(f.normal[b], from_centroid));
        if (score < best) {
          best = score;
          donor[a] = b;
        }
      }
    }
  });
  return donor;
}

}  // namespace

NormalEstimationStats estimate_normals(PointSet& points, const NormalEstimation& params, const KdTree* tree) {
  return estimate_normals(points.positions, points.normals, params, tree);
}

NormalEstimationStats estimate_normals(const std::vector<glm::dvec3>& point_positions, std::vector<glm::vec3>& normals,
                                       const NormalEstimation& params, const KdTree* tree,
                                       std::vector<std::uint32_t>* neighbor_lists) {
  if (neighbor_lists) neighbor_lists->clear();
  if (params.k < 3) throw std::invalid_argument("estimate_normals: k must be at least 3");
  const std::size_t n = point_positions.size();
  if (!normals.empty() && normals.size() != n)
    throw std::invalid_argument("estimate_normals: normals must be empty or one per position");
  if (n >= std::size_t(kNone)) throw std::invalid_argument("estimate_normals: too many samples");

  NormalEstimationStats stats;
  if (n == 0) return stats;
  if (normals.empty()) normals.assign(n, glm::vec3(0.0f));
  // Every normal given: nothing to estimate, and none of the per-sample arrays below is needed.
  if (params.only_missing && std::all_of(normals.begin(), normals.end(), is_known)) return stats;

  if (tree && tree->size() != n) throw std::invalid_argument("estimate_normals: the tree is not over these positions");
  // Everything below works on the samples permuted into Morton order ("ranks"), or in their own order
  // with the caller's tree.
  std::vector<std::uint32_t> order(n);
  std::vector<glm::dvec3> permuted;
  if (tree) {
    for (std::size_t r = 0; r < n; ++r) order[r] = std::uint32_t(r);
  } else {
    order = morton_order(point_positions);
    permuted.resize(n);
    for (std::size_t r = 0; r < n; ++r) permuted[r] = point_positions[order[r]];
  }
  const std::vector<glm::dvec3>& positions = tree ? point_positions : permuted;
  std::vector<glm::vec3> given(n);
  for (std::size_t r = 0; r < n; ++r) given[r] = normals[order[r]];
  std::vector<std::uint32_t> samples;  // ranks of the samples to estimate
  std::vector<std::uint32_t> local(n, kNone);
  for (std::size_t r = 0; r < n; ++r) {
    if (params.only_missing && is_known(given[r])) continue;
    local[r] = std::uint32_t(samples.size());
    samples.push_back(std::uint32_t(r));
  }
  if (samples.empty()) return stats;

  const std::size_t m = std::min(std::size_t(params.k), n);
  Fits f;
  {
    std::optional<KdTree> own;
    fit_planes(positions, tree ? *tree : own.emplace(positions), samples, m, f);
  }
  const detail::NormalGraph graph{positions, given, samples, local, f.neighbors, f.reach, m};
  resolve_degenerate(graph, f);
  const std::vector<std::uint32_t> donor = sharpen(graph, f, params.refine_creases);

  switch (params.orientation) {
    case NormalOrientation::none:
      break;
    case NormalOrientation::outward:
    case NormalOrientation::upward:
      detail::orient_along_spanning_tree(graph, params.orientation, f.normal, stats, params.side);
      break;
    case NormalOrientation::toward_viewpoint:
      for (std::size_t a = 0; a < samples.size(); ++a) {
        if (glm::dot(f.normal[a], params.viewpoint - positions[samples[a]]) < 0.0) {
          f.normal[a] = -f.normal[a];
          ++stats.flipped;
        }
      }
      break;
  }

  for (std::size_t a = 0; a < samples.size(); ++a) {
    glm::dvec3 normal = f.normal[donor[a]];
    if (glm::dot(normal, f.normal[a]) < 0.0) normal = -normal;
    normals[order[samples[a]]] = glm::vec3(glm::normalize(normal));
    if (f.fit[a] != Fit::plane) ++stats.unreliable;
  }
  stats.estimated = samples.size();
  if (neighbor_lists && tree) {  // with a tree the ranks are the positions' own indices
    if (samples.size() == n) {
      *neighbor_lists = std::move(f.neighbors);
    } else {
      neighbor_lists->assign(n * m, kNone);
      for (std::size_t a = 0; a < samples.size(); ++a)
        std::copy_n(f.neighbors.begin() + std::ptrdiff_t(a * m), m, neighbor_lists->begin() + std::ptrdiff_t(samples[a] * m));
    }
  }
  return stats;
}

}  // namespace ps
