#include "geom/neighbor_graph.h"

#include "geom/point_set.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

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
      tree.knn(positions[i], std::size_t(k) + 1, found);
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

std::vector<std::uint32_t> morton_order(const std::vector<glm::dvec3>& positions) {
  const Bounds b = bounds_of(positions);
  const glm::dvec3 ext = glm::max(b.extent(), glm::dvec3(1e-300));
  const double cell = std::max({ext.x, ext.y, ext.z}) / double((1u << 21) - 1);
  auto spread = [](std::uint64_t x) {
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffull;
    x = (x | x << 16) & 0x1f0000ff0000ffull;
    x = (x | x << 8) & 0x100f00f00f00f00full;
    x = (x | x << 4) & 0x10c30c30c30c30c3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
  };
  std::vector<std::uint64_t> code(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const glm::dvec3 q = (positions[i] - b.min) / cell;
    code[i] = spread(std::uint64_t(q.x)) | spread(std::uint64_t(q.y)) << 1 | spread(std::uint64_t(q.z)) << 2;
  }
  std::vector<std::uint32_t> order(positions.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t x, std::uint32_t y) { return code[x] != code[y] ? code[x] < code[y] : x < y; });
  return order;
}

}  // namespace ps
