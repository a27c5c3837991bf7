// Reading an LOD store (docs/FORMAT.md, "Store"): metadata, hierarchy, node payloads with checksums.
#pragma once

#include "io/json.h"
#include "io/store_format.h"
#include "splat/splat.h"

#include <string>
#include <vector>

namespace ps {

class Store {
 public:
  /// Opens the store directory: reads meta.json and hierarchy.bin. Throws InputError when it is not a
  /// complete store (an interrupted build leaves only <name>.building, which never opens).
  explicit Store(std::string dir);

  const std::string& dir() const { return dir_; }
  const JsonValue& meta() const { return meta_; }
  const StoreCube& cube() const { return cube_; }
  const std::vector<NodeRecord>& nodes() const { return nodes_; }
  /// Index of the node with `key`, or -1.
  long find(const NodeKey& key) const;

  /// Decodes a node's splats (checksum verified; InputError on mismatch). `octants` receives each
  /// splat's child octant when given.
  std::vector<Splat> read_splats(const NodeRecord& node, std::vector<std::uint8_t>* octants = nullptr) const;

  /// The cut at depth `level`: the nodes at that level plus the leaves above it (each surface region
  /// once). level < 0 means all leaves (the finest level).
  std::vector<const NodeRecord*> cut(int level) const;
  /// The splats of cut(level), decoded in node order (what `export --level` writes); the cut's largest
  /// node geometric error goes to `geometric_error` when given.
  std::vector<Splat> read_cut(int level, double* geometric_error = nullptr) const;
  int depth() const;  ///< deepest level

 private:
  std::string payload_path(std::uint32_t file) const;
  std::string dir_;
  JsonValue meta_;
  StoreCube cube_;
  std::vector<NodeRecord> nodes_;
};

}  // namespace ps
