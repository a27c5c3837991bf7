#include "geom/neighbor_graph.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace ps {

NeighborGraph build_neighbor_graph(const std::vector<glm::dvec3>& positions, const KdTree& tree, int k) {
  NeighborGraph g;
  g.k = k;
  const std::size_t n = positions.size();
  g.neighbors.resize(n * std::size_t(k));
  g.kth_distance.assign(n, 0.0f);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<Neighbor> found;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const std::size_t want = std::min(std::size_t(k) + 1, positions.size());
      if (i > r.begin() && found.size() == want)  // the previous position's farthest bounds this search
        tree.knn(positions[i], want, found, knn_bound(positions[i], positions[i - 1], found.back().distance_sq));
      else
        tree.knn(positions[i], want, found);
      std::size_t w = 0;
      double last = 0.0;
      for (const Neighbor& nb : found) {
        if (nb.index == i || w == std::size_t(k)) continue;
        g.neighbors[i * std::size_t(k) + w++] = nb.index;
        last = nb.distance_sq;
      }
      for (; w < std::size_t(k); ++w) g.neighbors[i * std::size_t(k) + w] = std::uint32_t(i);
      g.kth_distance[i] = float(std::sqrt(last));
    }
  });
  return g;
}

}  // namespace ps
