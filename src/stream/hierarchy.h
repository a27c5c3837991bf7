// The store's octree as the runtime walks it: nodes by index (the hierarchy file's order, level then
// Morton), with parent and child links, exact splat bounds, geometric errors and per-octant payload
// ranges. Built once when a store is opened; no I/O of payloads, no GL.
#pragma once

#include "io/store_reader.h"

#include <array>
#include <cstdint>
#include <vector>

namespace ps::stream {

inline constexpr std::uint64_t kSplatBytes = 32;  ///< compact splat (splat/compact_splat.h), on disk and on the GPU

struct StreamNode {
  NodeKey key;
  Bounds bounds;       ///< contains every splat's ellipse (the store's record, not the octree cell)
  Bounds cell;         ///< the octree cell (the frame the compact splats are decoded in)
  double error = 0.0;  ///< geometric error, object units
  std::uint32_t splats = 0;
  std::array<std::uint32_t, 8> octant_count{};  ///< the payload is sorted by child octant
  std::int32_t parent = -1;
  std::array<std::int32_t, 8> child{-1, -1, -1, -1, -1, -1, -1, -1};  ///< by octant, -1 = none
  bool leaf = true;
  bool damaged = false;  ///< the store reported its payload location bad at open: never loaded

  std::uint64_t bytes() const { return std::uint64_t(splats) * kSplatBytes; }
  std::uint32_t octant_begin(int o) const {
    std::uint32_t b = 0;
    for (int k = 0; k < o; ++k) b += octant_count[std::size_t(k)];
    return b;
  }
};

class Hierarchy {
 public:
  /// Links the store's records. Throws std::runtime_error when the store has no level-0 root.
  explicit Hierarchy(const Store& store);
  /// The same from records alone (sorted by key, every parent present; none damaged), e.g. synthetic
  /// hierarchies for benchmarks.
  Hierarchy(const std::vector<NodeRecord>& records, const StoreCube& cube);

  const std::vector<StreamNode>& nodes() const { return nodes_; }
  const StreamNode& operator[](std::int32_t i) const { return nodes_[std::size_t(i)]; }
  std::size_t size() const { return nodes_.size(); }
  std::int32_t root() const { return 0; }
  /// Largest payload of any node, bytes (the smallest host cache that can load every node).
  std::uint64_t largest_node_bytes() const { return largest_; }

 private:
  void link(const std::vector<NodeRecord>& records, const StoreCube& cube, const std::string& source);
  std::vector<StreamNode> nodes_;
  std::uint64_t largest_ = 0;
};

}  // namespace ps::stream
