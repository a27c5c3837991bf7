#include "geom/kdtree.h"

#include <nanoflann.hpp>

#include <algorithm>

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
