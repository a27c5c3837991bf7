#include "geom/kdtree.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ps {
namespace {

struct Adaptor {
  const std::vector<glm::dvec3>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i][int(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>, Adaptor, 3,
                                                 std::uint32_t>;
}  // namespace

struct KdTree::Impl {
  Adaptor adaptor;
  Tree tree;
  explicit Impl(const std::vector<glm::dvec3>& p)
      : adaptor{&p}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    tree.buildIndex();
  }
};

KdTree::KdTree(const std::vector<glm::dvec3>& positions) : impl_(std::make_unique<Impl>(positions)) {}
KdTree::~KdTree() = default;

std::size_t KdTree::size() const { return impl_->adaptor.points->size(); }

void KdTree::knn(const glm::dvec3& query, std::size_t k, std::vector<Neighbor>& out) const {
  k = std::min(k, size());
  thread_local std::vector<std::uint32_t> idx;  // reused: knn runs millions of times per build
  thread_local std::vector<double> d2;
  idx.resize(k);
  d2.resize(k);
  const double q[3] = {query.x, query.y, query.z};
  const std::size_t found = k ? impl_->tree.knnSearch(q, k, idx.data(), d2.data()) : 0;
  out.resize(found);
  for (std::size_t i = 0; i < found; ++i) out[i] = {idx[i], d2[i]};
}

void KdTree::knn(const glm::dvec3& query, std::size_t k, std::vector<Neighbor>& out, double bound_sq) const {
  k = std::min(k, size());
  if (k == 0 || !(bound_sq < std::numeric_limits<double>::infinity())) return knn(query, k, out);
  thread_local std::vector<std::uint32_t> idx;
  thread_local std::vector<double> d2;
  idx.resize(k);
  d2.resize(k);
  // nanoflann's k-NN result set reads its worst distance from the last slot, which init() sets to the
  // largest double; starting it at the bound prunes every subtree beyond it. A position at or beyond
  // the bound is then never taken, and none of the k nearest is (they all lie strictly within it), and
  // the visiting order of the rest is unchanged, so ties come out as without the bound.
  nanoflann::KNNResultSet<double, std::uint32_t> result(k);
  result.init(idx.data(), d2.data());
  d2[k - 1] = bound_sq;
  const double q[3] = {query.x, query.y, query.z};
  impl_->tree.findNeighbors(result, q, nanoflann::SearchParams());
  const std::size_t found = result.size();
  if (found < k) return knn(query, k, out);  // the bound was wrong: never for a correct caller
  out.resize(found);
  for (std::size_t i = 0; i < found; ++i) out[i] = {idx[i], d2[i]};
}

double knn_bound(const glm::dvec3& query, const glm::dvec3& previous, double previous_farthest_sq) {
  // Triangle inequality on the previous query's k neighbours; nanoflann's squared distances carry a
  // relative error of a few ulps (differences of doubles are correctly rounded), far below the 1e-9.
  const double s = std::sqrt(previous_farthest_sq) + glm::length(query - previous);
  return s * s * (1.0 + 1e-9);
}

void KdTree::radius(const glm::dvec3& query, double radius, std::vector<Neighbor>& out, bool nearest_first) const {
  thread_local std::vector<std::pair<std::uint32_t, double>> matches;  // reused, like knn's buffers
  matches.clear();
  const double q[3] = {query.x, query.y, query.z};
  // nanoflann's L2_Simple radius is squared; nudge it so that points exactly at `radius` are kept.
  const double r2 = radius * radius * (1.0 + 1e-12);
  impl_->tree.radiusSearch(q, r2, matches, nanoflann::SearchParams(32, 0.0f, nearest_first));
  out.resize(matches.size());
  for (std::size_t i = 0; i < matches.size(); ++i) out[i] = {matches[i].first, matches[i].second};
}

}  // namespace ps
