// Static 3-d k-d tree over double positions (nanoflann underneath): k-nearest and radius queries.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace ps {

/// A neighbour found by a query: index into the positions the tree was built on, squared distance.
struct Neighbor {
  std::uint32_t index;
  double distance_sq;
};

/// Immutable k-d tree. The positions vector must outlive the tree and must not change.
/// Queries are const and safe to call from many threads at once.
class KdTree {
 public:
  explicit KdTree(const std::vector<glm::dvec3>& positions);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  /// The min(k, size()) nearest positions to `query`, nearest first (the query point itself included
  /// when it is one of the positions). `out` is overwritten.
  void knn(const glm::dvec3& query, std::size_t k, std::vector<Neighbor>& out) const;

  /// The same result as knn(query, k, out), found faster when the caller knows a squared distance
  /// `bound_sq` within which at least min(k, size()) positions lie strictly (the search then prunes
  /// from the start instead of from when k positions are found). For queries walked in order, the
  /// previous query's farthest neighbour gives one: (|q - prev| + d_prev)^2 (knn_bound).
  void knn(const glm::dvec3& query, std::size_t k, std::vector<Neighbor>& out, double bound_sq) const;

  /// All positions within distance `radius` of `query` (inclusive), nearest first unless `nearest_first`
  /// is false (then in the tree's order: deterministic, and without the sort, which costs more than the
  /// search for large results). `out` is overwritten.
  void radius(const glm::dvec3& query, double radius, std::vector<Neighbor>& out, bool nearest_first = true) const;

  std::size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A squared distance within which the k nearest positions to `query` lie strictly, from a previous
/// query's position and the squared distance of its k-th nearest (for KdTree::knn's bounded form).
double knn_bound(const glm::dvec3& query, const glm::dvec3& previous, double previous_farthest_sq);

}  // namespace ps
