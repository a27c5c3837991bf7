#include "stream/hierarchy.h"

#include <algorithm>
#include <stdexcept>

namespace ps::stream {

Hierarchy::Hierarchy(const Store& store) {
  link(store.nodes(), store.cube(), store.dir());
  for (std::size_t i = 0; i < nodes_.size(); ++i) nodes_[i].damaged = !store.damage(i).empty();
}

Hierarchy::Hierarchy(const std::vector<NodeRecord>& records, const StoreCube& cube) {
  link(records, cube, "hierarchy");
}

void Hierarchy::link(const std::vector<NodeRecord>& records, const StoreCube& cube, const std::string& source) {
  if (records.empty() || records.front().key.level != 0)
    throw std::runtime_error(source + ": the hierarchy has no level-0 root node");
  nodes_.resize(records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    const NodeRecord& r = records[i];
    StreamNode& n = nodes_[i];
    n.key = r.key;
    n.bounds = r.bounds;
    n.cell = cube.box(r.key);
    n.error = double(r.geometric_error);
    n.splats = r.splat_count;
    n.octant_count = r.octant_count;
    n.leaf = r.is_leaf();
    largest_ = std::max(largest_, n.bytes());
    if (r.key.level > 0) {
      const NodeKey parent = r.key.parent();
      const auto it = std::lower_bound(records.begin(), records.begin() + long(i), parent,
                                       [](const NodeRecord& a, const NodeKey& k) { return a.key < k; });
      if (it == records.begin() + long(i) || !(it->key == parent))
        throw std::runtime_error(source + ": node " + r.key.name() + " has no parent");
      const long p = long(it - records.begin());
      n.parent = std::int32_t(p);
      nodes_[std::size_t(p)].child[std::size_t(r.key.octant_in_parent())] = std::int32_t(i);
    }
  }
}

}  // namespace ps::stream
