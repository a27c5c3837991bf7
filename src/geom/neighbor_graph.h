// k-nearest-neighbour graph with a local sample spacing per point, built in parallel.
#pragma once

#include "geom/kdtree.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace ps {

/// For every position, its k nearest other positions (nearest first) and the distance to the farthest
/// of them. Rows are padded with the point's own index when fewer than k others exist.
struct NeighborGraph {
  int k = 0;
  std::vector<std::uint32_t> neighbors;  ///< size() * k entries; row i is [i*k, i*k + k)
  std::vector<float> kth_distance;       ///< distance to the k-th neighbour (0 for isolated points)

  std::span<const std::uint32_t> row(std::size_t i) const {
    return {neighbors.data() + i * std::size_t(k), std::size_t(k)};
  }
};

/// Builds the graph with `tree` (built on `positions`). Deterministic whatever the thread count.
NeighborGraph build_neighbor_graph(const std::vector<glm::dvec3>& positions, const KdTree& tree, int k);

}  // namespace ps
